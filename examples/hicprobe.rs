use occupant::scenario::Scenario;
use occupant::simulate::{Keep, simulate};
use occupant::solver::Solvers;
fn main() {
    let s = Scenario::load(std::path::Path::new("scenarios/paper_impact.toml")).unwrap();
    let run = simulate(&s, Solvers::Analytic, None, Keep::Histories).unwrap();
    let r = run.heads[0].filtered_resultant();
    let mut out = String::new();
    for (t, a) in r {
        out += &format!("{t:e} {a:e}\n");
    }
    std::fs::write("/tmp/se/signal.txt", out).unwrap();
}
