//! The physical units a history column can be in: what a dataset's `Unit`
//! line or a CSV column's name suffix says, and the factor to SI.

/// A unit the readers know. Values in it times [`Unit::to_si`] give the
/// SI unit of its dimension ([`Unit::si`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Unit {
    /// standard gravity (g, 9.80665 m/s²)
    G,
    /// metre per second squared (m/s², the SI acceleration)
    MPerS2,
    /// metre (m, SI)
    M,
    /// millimetre (mm)
    Mm,
    /// micrometre (µm; `um` in ASCII-only files)
    Um,
    /// centimetre (cm)
    Cm,
    /// metre per second (m/s, SI)
    MPerS,
    /// kilometre per hour (km/h)
    KmPerH,
    /// radian (rad, SI)
    Rad,
    /// degree (deg)
    Deg,
    /// radian per second (rad/s, SI)
    RadPerS,
    /// degree per second (deg/s)
    DegPerS,
    /// radian per second squared (rad/s², SI)
    RadPerS2,
    /// newton (N, SI)
    N,
    /// kilonewton (kN)
    KN,
    /// newton metre (N·m, SI)
    Nm,
    /// second (s, SI)
    S,
    /// millisecond (ms)
    Ms,
    /// microsecond (µs, `us`)
    Us,
    /// joule (J, SI)
    J,
    /// kilogram (kg, SI)
    Kg,
    /// kilonewton metre (kN·m)
    KNm,
}

/// Standard gravity \[m/s²\], for accelerations in g.
pub const G: f64 = 9.80665;

impl Unit {
    /// The unit of an ISO-MME `Unit` line, in the spellings of ISO/TS
    /// 13499 and of real exports (`m/s**2`, `m/s^2`, `m/s2`, `m/s²`, `g`,
    /// `G`, `µm`, `um`, `mm`, `deg`, `N*m`, `N.m`, …; the micro sign as
    /// U+00B5 or the Greek U+03BC); `None` for any other. Whitespace
    /// around and inside (`N m`, `m / s`) is not significant.
    pub fn from_mme(text: &str) -> Option<Unit> {
        let t: String = text.split_whitespace().collect();
        Some(match t.as_str() {
            "g" | "G" | "gn" | "g0" | "gₙ" => Unit::G,
            "m/s**2" | "m/s^2" | "m/s2" | "m/s²" | "m/(s*s)" | "m/s/s" | "m*s**-2" | "m*s^-2"
            | "ms-2" | "m.s-2" => Unit::MPerS2,
            "m" => Unit::M,
            "mm" => Unit::Mm,
            "µm" | "μm" | "um" => Unit::Um,
            "cm" => Unit::Cm,
            "m/s" | "m*s**-1" | "m*s^-1" | "ms-1" | "m.s-1" => Unit::MPerS,
            "km/h" | "kph" | "kmh" | "km/hr" => Unit::KmPerH,
            "rad" => Unit::Rad,
            "deg" | "°" | "degree" | "degrees" | "Deg" | "DEG" => Unit::Deg,
            "rad/s" => Unit::RadPerS,
            "deg/s" | "°/s" | "Deg/s" | "DEG/S" => Unit::DegPerS,
            "rad/s**2" | "rad/s^2" | "rad/s2" | "rad/s²" => Unit::RadPerS2,
            "N" => Unit::N,
            "kN" | "KN" => Unit::KN,
            "Nm" | "N*m" | "N.m" | "N·m" | "N-m" => Unit::Nm,
            "kNm" | "kN*m" | "kN.m" | "kN·m" => Unit::KNm,
            "s" | "sec" => Unit::S,
            "ms" | "msec" => Unit::Ms,
            "µs" | "μs" | "us" => Unit::Us,
            "J" => Unit::J,
            "kg" => Unit::Kg,
            _ => return None,
        })
    }

    /// The unit our own CSV column names carry as a suffix (`head_a_g`,
    /// `x1_m`, `v1_m_per_s`); `None` for a name without one.
    pub fn from_suffix(name: &str) -> Option<Unit> {
        // longest suffixes first: `_m_per_s2` also ends in `_s2`
        const SUFFIXES: [(&str, Unit); 11] = [
            ("_rad_per_s2", Unit::RadPerS2),
            ("_m_per_s2", Unit::MPerS2),
            ("_rad_per_s", Unit::RadPerS),
            ("_m_per_s", Unit::MPerS),
            ("_rad", Unit::Rad),
            ("_deg", Unit::Deg),
            ("_mm", Unit::Mm),
            ("_m", Unit::M),
            ("_g", Unit::G),
            ("_n", Unit::N),
            ("_j", Unit::J),
        ];
        SUFFIXES
            .iter()
            .find(|(s, _)| name.ends_with(s))
            .map(|(_, u)| *u)
    }

    /// As written in an ISO-MME `Unit` line by our writer.
    pub fn mme(self) -> &'static str {
        match self {
            Unit::G => "g",
            Unit::MPerS2 => "m/s**2",
            Unit::M => "m",
            Unit::Mm => "mm",
            Unit::Um => "µm",
            Unit::Cm => "cm",
            Unit::MPerS => "m/s",
            Unit::KmPerH => "km/h",
            Unit::Rad => "rad",
            Unit::Deg => "deg",
            Unit::RadPerS => "rad/s",
            Unit::DegPerS => "deg/s",
            Unit::RadPerS2 => "rad/s**2",
            Unit::N => "N",
            Unit::KN => "kN",
            Unit::Nm => "Nm",
            Unit::S => "s",
            Unit::Ms => "ms",
            Unit::Us => "µs",
            Unit::J => "J",
            Unit::Kg => "kg",
            Unit::KNm => "kNm",
        }
    }

    /// The factor to the SI unit of the dimension.
    pub fn to_si(self) -> f64 {
        match self {
            Unit::G => G,
            Unit::Mm | Unit::Ms => 1e-3,
            Unit::Um | Unit::Us => 1e-6,
            Unit::Cm => 1e-2,
            Unit::KNm => 1e3,
            Unit::KmPerH => 1.0 / 3.6,
            Unit::Deg | Unit::DegPerS => std::f64::consts::PI / 180.0,
            Unit::KN => 1e3,
            _ => 1.0,
        }
    }

    /// The SI unit of the dimension.
    pub fn si(self) -> Unit {
        match self {
            Unit::G => Unit::MPerS2,
            Unit::Mm | Unit::Um | Unit::Cm => Unit::M,
            Unit::KNm => Unit::Nm,
            Unit::Us => Unit::S,
            Unit::KmPerH => Unit::MPerS,
            Unit::Deg => Unit::Rad,
            Unit::DegPerS => Unit::RadPerS,
            Unit::KN => Unit::N,
            Unit::Ms => Unit::S,
            u => u,
        }
    }

    /// The factor from `self` to `other`, when both measure one dimension.
    pub fn factor_to(self, other: Unit) -> Option<f64> {
        (self.si() == other.si()).then(|| self.to_si() / other.to_si())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn spellings_and_factors() {
        assert_eq!(Unit::from_mme("m/s**2"), Some(Unit::MPerS2));
        assert_eq!(Unit::from_mme(" g "), Some(Unit::G));
        assert_eq!(Unit::from_mme("furlong"), None);
        assert_eq!(Unit::from_suffix("a1_m_per_s2"), Some(Unit::MPerS2));
        assert_eq!(Unit::from_suffix("omega2_rad_per_s"), Some(Unit::RadPerS));
        assert_eq!(Unit::from_suffix("head_a_g"), Some(Unit::G));
        assert_eq!(Unit::from_suffix("x1_m"), Some(Unit::M));
        assert_eq!(Unit::from_suffix("energy"), None);
        assert_eq!(Unit::G.factor_to(Unit::MPerS2), Some(G));
        assert_eq!(Unit::G.factor_to(Unit::M), None);
    }
}
