//! The adaptive Dormand–Prince 8(5,3) method of Hairer, Nørsett and Wanner
//! ("Solving Ordinary Differential Equations I", 2nd ed., §II.5 and II.10;
//! their code DOP853), knowing no physics: it advances any first-order
//! system y' = f(t, y) of N states behind the [`Integrator`] seam RK4 uses.
//!
//! - **Steps**: 12 stages of an 8th-order method; the error estimate
//!   combines the 5th- and 3rd-order embedded solutions as DOP853 does
//!   (err = |h|·e5² / √(N·(e5² + 0.01·e3²)), e5, e3 the scaled norms), with
//!   scale atol + rtol·max(|y_i|, |y_new_i|) per component. A step is kept
//!   when err ≤ 1; the next is h·clamp(0.9·err^(−1/8), 0.333, 6) (never
//!   larger than a just-rejected step), the standard controller. The first
//!   step comes from DOP853's `hinit` heuristic (an explicit Euler probe of
//!   the second derivative); after a restart at an event the controller's
//!   last proposal is tried first.
//! - **Dense output**: every kept step carries DOP853's 7th-order
//!   interpolant (3 extra stages), so the point is moved to any time inside
//!   the last step without shortening steps: output times never change the
//!   trajectory. Only a `horizon` (a kink of f) ends a step early.
//! - **Events**: g is evaluated at every step end, every point asked for,
//!   and along the interpolant at most `event_scan` apart; the first crossing
//!   from g > 0 to g ≤ 0 is refined on the interpolant to [`EVENT_TOL`].
//! - **Work**: at most `max_steps` steps (kept and rejected) and no step
//!   below `min_step`; beyond either, an [`OdeFailure`] names the time.
//!
//! A step that makes the state non-finite is rejected and retried at a
//! third of its size, as one whose error is too large.
//!
//! **Why it is written here**, not taken from a crate: the solver needs what
//! the Rust ODE crates did not give together, on a fixed-size `[f64; N]` state
//! behind the same [`Integrator`] seam as RK4: event location refined on the
//! dense output (the head–panel contact), stops at a `horizon` where f has a
//! kink (a pulse table's corner), a cap on the work with a typed failure
//! naming the time, and rejection of non-finite steps. `ode_solvers`' Dop853,
//! the nearest, runs to an end time on nalgebra vectors (a second nalgebra
//! version beside ours) with a stop callback but no event root. The method is
//! checked against it (`val_dop853_against_ode_solvers_…` in
//! `tests/dop853_validation.rs`) and against closed forms.

use super::ode::{AtEvent, EVENT_TOL, Event, Integrator, OdeFailure, OdeSystem, bracketed_root};

/// Tolerances and bounds of a [`Dop853`] integration.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Dop853Settings {
    /// Relative tolerance of the local error, per component.
    pub rtol: f64,
    /// Absolute tolerance of the local error, per component, in the
    /// components' own units.
    pub atol: f64,
    /// The longest step.
    pub max_step: f64,
    /// The shortest step: needing one below it is a failure.
    pub min_step: f64,
    /// The most steps, kept and rejected, over the integrator's life.
    pub max_steps: u64,
    /// The event function is sampled at least this often along the
    /// interpolant, so a dip below zero longer than this is never missed.
    pub event_scan: f64,
}

impl Default for Dop853Settings {
    /// Hairer's own defaults where DOP853 has them (rtol, atol 1e-6 would
    /// be its test values; 1e-9 is a common engineering choice), unbounded
    /// steps, and events sampled only at step ends and asked-for points.
    fn default() -> Self {
        Dop853Settings {
            rtol: 1e-9,
            atol: 1e-12,
            max_step: f64::INFINITY,
            min_step: 0.0,
            max_steps: 10_000_000,
            event_scan: f64::INFINITY,
        }
    }
}

/// The controller's safety factor and its bounds on the step ratio.
const SAFETY: f64 = 0.9;
const MIN_FACTOR: f64 = 0.333;
const MAX_FACTOR: f64 = 6.0;

// The coefficients of DOP853 (Hairer's dop853.f; the same digits as scipy's
// `_ivp/dop853_coefficients.py`). Rows 0–11 of A are the method's stages;
// row 12 holds the weights b of the 8th-order solution and is also the
// first-same-as-last stage f(t + h, y_new); rows 13–15 are the dense
// output's extra stages. E5: the 5th-order error weights; BHH: the weights
// whose difference from b gives the 3rd-order estimate; D: the interpolant's
// coefficients of degree 4–7 on all 16 stages.
#[rustfmt::skip]
#[allow(clippy::excessive_precision)] // the published digits, as printed
const C: [f64; 16] = [0.0, 0.526001519587677318785587544488e-01, 0.789002279381515978178381316732e-01, 0.118350341907227396726757197510, 0.281649658092772603273242802490, 0.333333333333333333333333333333, 0.25, 0.307692307692307692307692307692, 0.651282051282051282051282051282, 0.6, 0.857142857142857142857142857142, 1.0, 1.0, 0.1, 0.2, 0.777777777777777777777777777778];
#[rustfmt::skip]
#[allow(clippy::excessive_precision)] // the published digits, as printed
const A: [[f64; 16]; 16] = [
    [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    [5.26001519587677318785587544488e-2, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    [1.97250569845378994544595329183e-2, 5.91751709536136983633785987549e-2, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    [2.95875854768068491816892993775e-2, 0.0, 8.87627564304205475450678981324e-2, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    [2.41365134159266685502369798665e-1, 0.0, -8.84549479328286085344864962717e-1, 9.24834003261792003115737966543e-1, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    [3.7037037037037037037037037037e-2, 0.0, 0.0, 1.70828608729473871279604482173e-1, 1.25467687566822425016691814123e-1, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    [3.7109375e-2, 0.0, 0.0, 1.70252211019544039314978060272e-1, 6.02165389804559606850219397283e-2, -1.7578125e-2, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    [3.70920001185047927108779319836e-2, 0.0, 0.0, 1.70383925712239993810214054705e-1, 1.07262030446373284651809199168e-1, -1.53194377486244017527936158236e-2, 8.27378916381402288758473766002e-3, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    [6.24110958716075717114429577812e-1, 0.0, 0.0, -3.36089262944694129406857109825, -8.68219346841726006818189891453e-1, 2.75920996994467083049415600797e1, 2.01540675504778934086186788979e1, -4.34898841810699588477366255144e1, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    [4.77662536438264365890433908527e-1, 0.0, 0.0, -2.48811461997166764192642586468, -5.90290826836842996371446475743e-1, 2.12300514481811942347288949897e1, 1.52792336328824235832596922938e1, -3.32882109689848629194453265587e1, -2.03312017085086261358222928593e-2, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    [-9.3714243008598732571704021658e-1, 0.0, 0.0, 5.18637242884406370830023853209, 1.09143734899672957818500254654, -8.14978701074692612513997267357, -1.85200656599969598641566180701e1, 2.27394870993505042818970056734e1, 2.49360555267965238987089396762, -3.0467644718982195003823669022, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    [2.27331014751653820792359768449, 0.0, 0.0, -1.05344954667372501984066689879e1, -2.00087205822486249909675718444, -1.79589318631187989172765950534e1, 2.79488845294199600508499808837e1, -2.85899827713502369474065508674, -8.87285693353062954433549289258, 1.23605671757943030647266201528e1, 6.43392746015763530355970484046e-1, 0.0, 0.0, 0.0, 0.0, 0.0],
    [5.42937341165687622380535766363e-2, 0.0, 0.0, 0.0, 0.0, 4.45031289275240888144113950566, 1.89151789931450038304281599044, -5.8012039600105847814672114227, 3.1116436695781989440891606237e-1, -1.52160949662516078556178806805e-1, 2.01365400804030348374776537501e-1, 4.47106157277725905176885569043e-2, 0.0, 0.0, 0.0, 0.0],
    [5.61675022830479523392909219681e-2, 0.0, 0.0, 0.0, 0.0, 0.0, 2.53500210216624811088794765333e-1, -2.46239037470802489917441475441e-1, -1.24191423263816360469010140626e-1, 1.5329179827876569731206322685e-1, 8.20105229563468988491666602057e-3, 7.56789766054569976138603589584e-3, -8.298e-3, 0.0, 0.0, 0.0],
    [3.18346481635021405060768473261e-2, 0.0, 0.0, 0.0, 0.0, 2.83009096723667755288322961402e-2, 5.35419883074385676223797384372e-2, -5.49237485713909884646569340306e-2, 0.0, 0.0, -1.08347328697249322858509316994e-4, 3.82571090835658412954920192323e-4, -3.40465008687404560802977114492e-4, 1.41312443674632500278074618366e-1, 0.0, 0.0],
    [-4.28896301583791923408573538692e-1, 0.0, 0.0, 0.0, 0.0, -4.69762141536116384314449447206, 7.68342119606259904184240953878, 4.06898981839711007970213554331, 3.56727187455281109270669543021e-1, 0.0, 0.0, 0.0, -1.39902416515901462129418009734e-3, 2.9475147891527723389556272149, -9.15095847217987001081870187138, 0.0],
];
#[rustfmt::skip]
#[allow(clippy::excessive_precision)] // the published digits, as printed
const D: [[f64; 16]; 4] = [
    [-0.84289382761090128651353491142e+1, 0.0, 0.0, 0.0, 0.0, 0.56671495351937776962531783590, -0.30689499459498916912797304727e+1, 0.23846676565120698287728149680e+1, 0.21170345824450282767155149946e+1, -0.87139158377797299206789907490, 0.22404374302607882758541771650e+1, 0.63157877876946881815570249290, -0.88990336451333310820698117400e-1, 0.18148505520854727256656404962e+2, -0.91946323924783554000451984436e+1, -0.44360363875948939664310572000e+1],
    [0.10427508642579134603413151009e+2, 0.0, 0.0, 0.0, 0.0, 0.24228349177525818288430175319e+3, 0.16520045171727028198505394887e+3, -0.37454675472269020279518312152e+3, -0.22113666853125306036270938578e+2, 0.77334326684722638389603898808e+1, -0.30674084731089398182061213626e+2, -0.93321305264302278729567221706e+1, 0.15697238121770843886131091075e+2, -0.31139403219565177677282850411e+2, -0.93529243588444783865713862664e+1, 0.35816841486394083752465898540e+2],
    [0.19985053242002433820987653617e+2, 0.0, 0.0, 0.0, 0.0, -0.38703730874935176555105901742e+3, -0.18917813819516756882830838328e+3, 0.52780815920542364900561016686e+3, -0.11573902539959630126141871134e+2, 0.68812326946963000169666922661e+1, -0.10006050966910838403183860980e+1, 0.77771377980534432092869265740, -0.27782057523535084065932004339e+1, -0.60196695231264120758267380846e+2, 0.84320405506677161018159903784e+2, 0.11992291136182789328035130030e+2],
    [-0.25693933462703749003312586129e+2, 0.0, 0.0, 0.0, 0.0, -0.15418974869023643374053993627e+3, -0.23152937917604549567536039109e+3, 0.35763911791061412378285349910e+3, 0.93405324183624310003907691704e+2, -0.37458323136451633156875139351e+2, 0.10409964950896230045147246184e+3, 0.29840293426660503123344363579e+2, -0.43533456590011143754432175058e+2, 0.96324553959188282948394950600e+2, -0.39177261675615439165231486172e+2, -0.14972683625798562581422125276e+3],
];
#[rustfmt::skip]
#[allow(clippy::excessive_precision)] // the published digits, as printed
const E5: [f64; 12] = [0.1312004499419488073250102996e-1, 0.0, 0.0, 0.0, 0.0, -0.1225156446376204440720569753e+1, -0.4957589496572501915214079952, 0.1664377182454986536961530415e+1, -0.3503288487499736816886487290, 0.3341791187130174790297318841, 0.8192320648511571246570742613e-1, -0.2235530786388629525884427845e-1];
#[rustfmt::skip]
#[allow(clippy::excessive_precision)] // the published digits, as printed
const BHH: [f64; 12] = [0.244094488188976377952755905512, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.733846688281611857341361741547, 0.0, 0.0, 0.220588235294117647058823529412e-1];

/// The 7th-order interpolant of one kept step on [t0, t1].
#[derive(Clone, Debug)]
struct Interpolant<const N: usize> {
    t0: f64,
    t1: f64,
    r: [[f64; N]; 8],
}

impl<const N: usize> Interpolant<N> {
    /// The solution at `t` in [t0, t1] (DOP853's `contd8`).
    fn at(&self, t: f64) -> [f64; N] {
        let s = (t - self.t0) / (self.t1 - self.t0);
        let s1 = 1.0 - s;
        let r = &self.r;
        std::array::from_fn(|i| {
            let mut p = r[7][i];
            p = r[6][i] + s * p;
            p = r[5][i] + s1 * p;
            p = r[4][i] + s * p;
            p = r[3][i] + s1 * p;
            p = r[2][i] + s * p;
            p = r[1][i] + s1 * p;
            r[0][i] + s * p
        })
    }
}

/// y + h·Σ_j a_j·k_j over the first `stages` stages.
#[inline]
fn combine<const N: usize>(
    y: &[f64; N],
    h: f64,
    a: &[f64; 16],
    k: &[[f64; N]; 16],
    stages: usize,
) -> [f64; N] {
    std::array::from_fn(|i| {
        let mut sum = 0.0;
        for (aj, kj) in a.iter().zip(k.iter()).take(stages) {
            sum += aj * kj[i];
        }
        y[i] + h * sum
    })
}

/// Adaptive DOP853 from a current point (t, y), which lies inside (or at the
/// end of) the last kept step.
#[derive(Clone, Debug)]
pub struct Dop853<const N: usize> {
    settings: Dop853Settings,
    /// The point last advanced to.
    t: f64,
    y: [f64; N],
    dydt: Option<[f64; N]>,
    /// The end of the last kept step, with f there once known (the next
    /// step's first stage).
    front_t: f64,
    front_y: [f64; N],
    front_f: Option<[f64; N]>,
    /// The last kept step's interpolant; `None` at a (re)start.
    last: Option<Interpolant<N>>,
    /// The step the controller proposes next; `None`: ask `hinit`.
    h_next: Option<f64>,
    kept: u64,
    rejected: u64,
}

impl<const N: usize> Dop853<N> {
    /// An integrator starting at (t0, y0) with these settings.
    pub fn new(t0: f64, y0: [f64; N], settings: Dop853Settings) -> Self {
        Dop853 {
            settings,
            t: t0,
            y: y0,
            dydt: None,
            front_t: t0,
            front_y: y0,
            front_f: None,
            last: None,
            h_next: None,
            kept: 0,
            rejected: 0,
        }
    }

    /// The settings it runs with.
    pub fn settings(&self) -> &Dop853Settings {
        &self.settings
    }

    /// Steps taken so far: (kept, rejected).
    pub fn step_counts(&self) -> (u64, u64) {
        (self.kept, self.rejected)
    }

    /// Advances to `t1` with no horizon and no event.
    pub fn advance_to<S: OdeSystem<N>>(&mut self, system: &S, t1: f64) -> Result<(), OdeFailure> {
        self.advance_within(system, t1, f64::INFINITY)
    }

    /// The weighted RMS-like norm's scale of component i.
    #[inline]
    fn scale(&self, y: f64, y_new: f64) -> f64 {
        self.settings.atol + self.settings.rtol * y.abs().max(y_new.abs())
    }

    /// DOP853's initial step: h0 from the sizes of y and f, refined by an
    /// explicit Euler probe of the second derivative so that
    /// h^8·max(‖f‖, ‖y''‖) = 0.01; at most 100·h0 and `max_step`.
    fn initial_step<S: OdeSystem<N>>(&self, system: &S, f0: &[f64; N], room: f64) -> f64 {
        let (t, y) = (self.front_t, &self.front_y);
        let max_step = self.settings.max_step.min(room);
        let (mut dnf, mut dny) = (0.0, 0.0);
        let controlled = system.error_controlled().min(N);
        for i in 0..controlled {
            let sk = self.scale(y[i], 0.0);
            dnf += (f0[i] / sk).powi(2);
            dny += (y[i] / sk).powi(2);
        }
        let h0 = if dnf <= 1e-10 || dny <= 1e-10 {
            1e-6
        } else {
            (dny / dnf).sqrt() * 0.01
        }
        .min(max_step);
        let y1: [f64; N] = std::array::from_fn(|i| y[i] + h0 * f0[i]);
        let f1 = system.derivative(t + h0, &y1);
        let mut der2 = 0.0;
        for i in 0..controlled {
            der2 += ((f1[i] - f0[i]) / self.scale(y[i], 0.0)).powi(2);
        }
        let der2 = der2.sqrt() / h0;
        let der12 = der2.abs().max(dnf.sqrt());
        let h1 = if !der12.is_finite() {
            h0 * 1e-3
        } else if der12 <= 1e-15 {
            (h0 * 1e-3).max(1e-6)
        } else {
            (0.01 / der12).powf(1.0 / 8.0)
        };
        (100.0 * h0).min(h1).min(max_step)
    }

    /// Takes one kept step from the front, ending on `horizon` if it reaches it.
    fn step<S: OdeSystem<N>>(&mut self, system: &S, horizon: f64) -> Result<(), OdeFailure> {
        let (t, y) = (self.front_t, self.front_y);
        let f0 = *self.front_f.get_or_insert_with(|| system.derivative(t, &y));
        let room = horizon - t;
        let mut h = match self.h_next {
            Some(h) => h.min(self.settings.max_step),
            None => self.initial_step(system, &f0, room),
        };
        let mut k = [[0.0; N]; 16];
        k[0] = f0;
        let mut rejected = false;
        loop {
            if self.kept + self.rejected >= self.settings.max_steps {
                return Err(OdeFailure::TooManySteps {
                    t,
                    steps: self.kept + self.rejected,
                });
            }
            // land on the horizon rather than leave a sliver before it
            let lands = h >= room * (1.0 - 1e-3);
            if lands {
                h = room;
            }
            let t_new = if lands { horizon } else { t + h };
            if h < self.settings.min_step || t_new <= t {
                return Err(OdeFailure::StepTooSmall { t, h });
            }
            for s in 1..12 {
                let ys = combine(&y, h, &A[s], &k, s);
                k[s] = system.derivative(t + C[s] * h, &ys);
            }
            let y_new = combine(&y, h, &A[12], &k, 12);
            let (mut e5, mut e3) = (0.0, 0.0);
            // the states the error is controlled on (quadratures riding
            // along, as the dampers' dissipation, are not)
            let controlled = system.error_controlled().min(N);
            for i in 0..controlled {
                let sk = self.scale(y[i], y_new[i]);
                let (mut d5, mut d3) = (0.0, 0.0);
                for j in 0..12 {
                    d5 += E5[j] * k[j][i];
                    d3 += (A[12][j] - BHH[j]) * k[j][i];
                }
                e5 += (d5 / sk).powi(2);
                e3 += (d3 / sk).powi(2);
            }
            let deno = match e5 + 0.01 * e3 {
                d if d > 0.0 => d,
                _ => 1.0,
            };
            let err = h.abs() * e5 / (controlled as f64 * deno).sqrt();
            if !err.is_finite() || !y_new.iter().all(|v| v.is_finite()) {
                self.rejected += 1;
                rejected = true;
                h *= MIN_FACTOR;
                continue;
            }
            let fac11 = err.powf(1.0 / 8.0);
            if err > 1.0 {
                self.rejected += 1;
                rejected = true;
                h /= (1.0 / MIN_FACTOR).min(fac11 / SAFETY);
                continue;
            }
            // kept: the first-same-as-last stage, then the interpolant
            k[12] = system.derivative(t_new, &y_new);
            for s in 13..16 {
                let ys = combine(&y, h, &A[s], &k, s);
                k[s] = system.derivative(t + C[s] * h, &ys);
            }
            let mut r = [[0.0; N]; 8];
            for i in 0..N {
                let dy = y_new[i] - y[i];
                let bspl = h * k[0][i] - dy;
                r[0][i] = y[i];
                r[1][i] = dy;
                r[2][i] = bspl;
                r[3][i] = dy - h * k[12][i] - bspl;
                for (m, d) in D.iter().enumerate() {
                    let mut sum = 0.0;
                    for j in 0..16 {
                        sum += d[j] * k[j][i];
                    }
                    r[4 + m][i] = h * sum;
                }
            }
            let factor = (SAFETY / fac11).clamp(MIN_FACTOR, MAX_FACTOR);
            let mut h_new = h * factor;
            if rejected {
                h_new = h_new.min(h);
            }
            // a step shortened only to land on the horizon says nothing
            // about the next one
            if lands && !rejected {
                h_new = h_new.max(self.h_next.unwrap_or(h_new));
            }
            self.h_next = Some(h_new);
            self.kept += 1;
            self.last = Some(Interpolant {
                t0: t,
                t1: t_new,
                r,
            });
            self.front_t = t_new;
            self.front_y = y_new;
            self.front_f = Some(k[12]);
            return Ok(());
        }
    }

    /// The solution at `t` within the last kept step (its end exactly).
    fn solution_at(&self, t: f64) -> [f64; N] {
        match &self.last {
            Some(step) if t != self.front_t => step.at(t),
            _ => self.front_y,
        }
    }

    /// Makes `hit` the point and the start of the next step, afresh.
    fn restart_at(&mut self, hit: &Event<N>) {
        self.t = hit.t;
        self.y = hit.y;
        self.dydt = None;
        self.front_t = hit.t;
        self.front_y = hit.y;
        self.front_f = None;
        self.last = None;
        // h_next stays: the controller's proposal beats a fresh `hinit`
        // here (on paper_impact's four switches, 4 % fewer evaluations)
    }
}

impl<const N: usize> Integrator<N> for Dop853<N> {
    fn t(&self) -> f64 {
        self.t
    }

    fn y(&self) -> &[f64; N] {
        &self.y
    }

    fn forget_derivative(&mut self) {
        self.dydt = None;
        if self.front_t == self.t {
            // the last stage of the step that ended here is the old side's
            self.front_f = None;
        }
    }

    fn derivative<S: OdeSystem<N>>(&mut self, system: &S) -> [f64; N] {
        if let Some(d) = self.dydt {
            return d;
        }
        let d = match self.front_f {
            Some(f) if self.t == self.front_t => f,
            _ => system.derivative(self.t, &self.y),
        };
        self.dydt = Some(d);
        d
    }

    fn advance_watching<S: OdeSystem<N>, G: Fn(f64, &[f64; N]) -> f64>(
        &mut self,
        system: &S,
        t1: f64,
        horizon: f64,
        event: Option<G>,
        at_event: AtEvent,
    ) -> Result<Option<Event<N>>, OdeFailure> {
        if t1 <= self.t {
            return Ok(None);
        }
        let horizon = horizon.max(t1);
        let mut found = None;
        // the start of the stretch still to watch, and g there
        let mut a = self.t;
        let mut ga = event.as_ref().map(|g| g(a, &self.y));
        loop {
            if self.front_t <= a {
                self.step(system, horizon)?;
            }
            let b = self.front_t.min(t1);
            if let (Some(g), Some(g0)) = (&event, ga) {
                // (a whole number of scans up to round-off is that number)
                let pieces = ((b - a) / self.settings.event_scan - 1e-9)
                    .ceil()
                    .clamp(1.0, 1e9) as u64;
                let (mut ta, mut g_ta) = (a, g0);
                for p in 1..=pieces {
                    let tb = if p == pieces {
                        b
                    } else {
                        a + (b - a) * (p as f64 / pieces as f64)
                    };
                    let yb = self.solution_at(tb);
                    let g_tb = g(tb, &yb);
                    if g_ta > 0.0 && g_tb <= 0.0 {
                        let s = bracketed_root(
                            |s| g(ta + s, &self.solution_at(ta + s)),
                            g_ta,
                            tb - ta,
                            g_tb,
                            EVENT_TOL,
                        );
                        let t_hit = if s >= tb - ta { tb } else { ta + s };
                        let hit = Event {
                            t: t_hit,
                            y: self.solution_at(t_hit),
                        };
                        if at_event == AtEvent::Stop {
                            self.restart_at(&hit);
                            return Ok(Some(hit));
                        }
                        found = Some(hit);
                        break;
                    }
                    (ta, g_ta) = (tb, g_tb);
                }
                // only the first crossing counts
                ga = if found.is_some() { None } else { Some(g_ta) };
            }
            if b >= t1 {
                self.t = t1;
                self.y = self.solution_at(t1);
                self.dydt = None;
                return Ok(found);
            }
            a = b;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::solver::ode::test_systems::{Growth, Oscillator};

    fn tolerances(rtol: f64, atol: f64) -> Dop853Settings {
        Dop853Settings {
            rtol,
            atol,
            ..Dop853Settings::default()
        }
    }

    /// The oscillator from (1, 0) to `t_end` at `rtol`: (|error of y0|, kept steps).
    fn oscillator_error(rtol: f64, t_end: f64) -> (f64, u64) {
        let mut d = Dop853::new(0.0, [1.0, 0.0], tolerances(rtol, rtol * 1e-3));
        d.advance_to(&Oscillator, t_end).unwrap();
        ((d.y()[0] - t_end.cos()).abs(), d.step_counts().0)
    }

    #[test]
    fn val_exponential_growth_matches_closed_form() {
        const TOL: f64 = 1e-11;
        let mut d = Dop853::new(0.0, [1.0], tolerances(1e-12, 1e-14));
        d.advance_to(&Growth, 1.0).unwrap();
        let err = (d.y()[0] - 1f64.exp()).abs();
        assert!(err < TOL, "y(1) = {} vs e: error {err:.3e}", d.y()[0]);
        assert_eq!(d.t(), 1.0);
        assert!(d.step_counts().0 < 30, "steps {:?}", d.step_counts());
    }

    #[test]
    fn val_harmonic_oscillator_to_1e10_in_few_steps() {
        const TOL: f64 = 1e-10;
        let t_end = 10.0;
        let (err, kept) = oscillator_error(1e-11, t_end);
        assert!(err < TOL, "error {err:.3e} at t = {t_end}");
        // RK4 would need about 3000 steps for the same error
        assert!(kept < 100, "{kept} steps");
    }

    #[test]
    fn val_dense_output_between_steps_matches_closed_form() {
        const TOL: f64 = 1e-10;
        let mut d = Dop853::new(0.0, [1.0, 0.0], tolerances(1e-11, 1e-14));
        let mut worst: f64 = 0.0;
        for k in 1..=1000 {
            let t = k as f64 * 0.01;
            d.advance_to(&Oscillator, t).unwrap();
            assert_eq!(d.t(), t, "lands exactly on the output time");
            worst = worst
                .max((d.y()[0] - t.cos()).abs())
                .max((d.y()[1] + t.sin()).abs());
        }
        assert!(worst < TOL, "worst interpolated error {worst:.3e}");
        let kept = d.step_counts().0;
        assert!(
            kept < 100,
            "{kept} steps: output times must not shorten the steps"
        );
    }

    #[test]
    fn output_times_do_not_change_the_trajectory() {
        let mut once = Dop853::new(0.0, [1.0, 0.0], tolerances(1e-9, 1e-12));
        once.advance_to(&Oscillator, 7.0).unwrap();
        let mut pieces = Dop853::new(0.0, [1.0, 0.0], tolerances(1e-9, 1e-12));
        for k in 1..=700 {
            pieces.derivative(&Oscillator);
            pieces.advance_to(&Oscillator, k as f64 * 0.01).unwrap();
        }
        assert_eq!(pieces.t(), 7.0);
        assert!((once.y()[0] - pieces.y()[0]).abs() < 1e-15);
        assert_eq!(once.step_counts(), pieces.step_counts());
    }

    #[test]
    fn val_eighth_order_error_against_steps() {
        // global error ∝ n⁻⁸ for n steps: the slope of log(error) against
        // log(steps) between two tolerances is the order
        let (e1, n1) = oscillator_error(1e-7, 20.0);
        let (e2, n2) = oscillator_error(1e-11, 20.0);
        let order = (e1 / e2).ln() / (n2 as f64 / n1 as f64).ln();
        assert!(
            (6.5..10.0).contains(&order),
            "order {order:.2}: errors {e1:.3e} ({n1} steps), {e2:.3e} ({n2} steps)"
        );
    }

    #[test]
    fn steps_end_on_the_horizon() {
        let mut d = Dop853::new(0.0, [1.0, 0.0], tolerances(1e-9, 1e-12));
        d.advance_within(&Oscillator, 0.3, 1.0).unwrap();
        d.advance_within(&Oscillator, 1.0, 1.0).unwrap();
        assert_eq!(d.front_t, 1.0, "a step ends on the horizon");
        assert_eq!(d.last.as_ref().map(|s| s.t1), Some(1.0));
        d.advance_within(&Oscillator, 1.5, 3.0).unwrap();
        assert!(d.front_t <= 3.0, "no step passes the horizon");
    }

    #[test]
    fn val_event_time_of_the_oscillator_crossing_zero() {
        const TOL: f64 = 1e-10;
        let g = |_t: f64, y: &[f64; 2]| y[0];
        let mut d = Dop853::new(0.0, [1.0, 0.0], tolerances(1e-12, 1e-15));
        let event = d
            .advance_watching(&Oscillator, 3.0, f64::INFINITY, Some(g), AtEvent::Continue)
            .unwrap()
            .expect("an event");
        assert!(
            (event.t - std::f64::consts::FRAC_PI_2).abs() < TOL,
            "t = {}",
            event.t
        );
        assert!(event.y[0].abs() < 1e-11);
        assert_eq!(d.t(), 3.0, "went on to the target");
        // watching does not change the trajectory
        let mut plain = Dop853::new(0.0, [1.0, 0.0], tolerances(1e-12, 1e-15));
        plain.advance_to(&Oscillator, 3.0).unwrap();
        assert_eq!(plain.y(), d.y());
        // stopping leaves the integrator at the event, and it goes on from there
        let mut stop = Dop853::new(0.0, [1.0, 0.0], tolerances(1e-12, 1e-15));
        let hit = stop
            .advance_watching(&Oscillator, 3.0, f64::INFINITY, Some(g), AtEvent::Stop)
            .unwrap()
            .unwrap();
        assert_eq!((stop.t(), *stop.y()), (hit.t, hit.y));
        stop.advance_to(&Oscillator, 3.0).unwrap();
        assert!((stop.y()[0] - 3f64.cos()).abs() < 1e-10);
        // a crossing from ≤ 0 to > 0 is not an event
        let mut up = Dop853::new(0.0, [-1.0, 0.0], tolerances(1e-9, 1e-12));
        let none = up
            .advance_watching(&Oscillator, 3.0, f64::INFINITY, Some(g), AtEvent::Continue)
            .unwrap();
        assert_eq!(none, None);
    }

    #[test]
    fn a_short_dip_between_step_ends_is_seen_by_the_scan() {
        // g = (t − 1)² − 1e-6 is ≤ 0 only on [0.999, 1.001]; y' = 0 lets the
        // steps grow far past that width
        struct Still;
        impl OdeSystem<1> for Still {
            fn derivative(&self, _t: f64, _y: &[f64; 1]) -> [f64; 1] {
                [0.0]
            }
        }
        let g = |t: f64, _y: &[f64; 1]| (t - 1.0).powi(2) - 1e-6;
        let run = |scan: f64| {
            let settings = Dop853Settings {
                event_scan: scan,
                ..Dop853Settings::default()
            };
            Dop853::new(0.0, [0.0], settings)
                .advance_watching(&Still, 3.0, f64::INFINITY, Some(g), AtEvent::Continue)
                .unwrap()
        };
        assert_eq!(run(f64::INFINITY), None, "steps alone step over the dip");
        let hit = run(1e-3).expect("the scan finds it");
        assert!((hit.t - 0.999).abs() < 1e-9, "t = {}", hit.t);
    }

    #[test]
    fn a_blowup_is_reported_not_looped_on() {
        struct Blowup;
        impl OdeSystem<1> for Blowup {
            fn derivative(&self, _t: f64, y: &[f64; 1]) -> [f64; 1] {
                [y[0] * y[0]]
            }
        }
        // y = 1/(1 − t) blows up at t = 1
        let settings = Dop853Settings {
            min_step: 1e-12,
            ..Dop853Settings::default()
        };
        let r = Dop853::new(0.0, [1.0], settings).advance_to(&Blowup, 2.0);
        assert!(
            matches!(r, Err(OdeFailure::StepTooSmall { t, .. }) if (t - 1.0).abs() < 1e-3),
            "{r:?}"
        );
        let settings = Dop853Settings {
            max_steps: 50,
            ..Dop853Settings::default()
        };
        let r = Dop853::new(0.0, [1.0], settings).advance_to(&Blowup, 2.0);
        assert!(
            matches!(r, Err(OdeFailure::TooManySteps { steps: 50, .. })),
            "{r:?}"
        );
    }
}
