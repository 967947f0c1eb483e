use rocksph::state::*;
struct T<'a> {
    inner: &'a mut dyn Stepper,
    n: u64,
    id: usize,
    h2: f64,
}
impl<'a> Stepper for T<'a> {
    fn info(&self) -> BackendInfo {
        self.inner.info()
    }
    fn upload(&mut self, s: &ParticleState) -> Result<(), SolverError> {
        self.inner.upload(s)
    }
    fn advance(&mut self, steps: &[StepControl]) -> Result<(), SolverError> {
        for st in steps {
            self.inner.advance(std::slice::from_ref(st))?;
            self.n += 1;
            if self.n >= 1800 && self.n % 10 == 0 {
                let s = self.inner.download()?;
                let i = self.id;
                let nb: Vec<usize> = (0..s.len())
                    .filter(|&j| {
                        j != i && {
                            let d: f64 = (0..3).map(|a| (s.x[j][a] - s.x[i][a]).powi(2)).sum();
                            d < self.h2
                        }
                    })
                    .collect();
                let nbr: Vec<String> = nb
                    .iter()
                    .map(|&j| format!("{}:{:.2}", j, s.rho[j] / 2670.0))
                    .collect();
                println!(
                    "step {} rho/rho0 {:.4} D {:.2} v [{:.1},{:.1}] nb {} {:?}",
                    self.n,
                    s.rho[i] / 2670.0,
                    s.damage[i],
                    s.v[i][0],
                    s.v[i][1],
                    nb.len(),
                    nbr
                );
            }
        }
        Ok(())
    }
    fn diagnostics(&mut self) -> Result<Diagnostics, SolverError> {
        self.inner.diagnostics()
    }
    fn download(&mut self) -> Result<ParticleState, SolverError> {
        self.inner.download()
    }
}
fn main() {
    let text = std::fs::read_to_string("cases/impact-2d.json").unwrap();
    let c = rocksph::case::Case::from_json(
        &text,
        &[
            "output.vtk_every=0".to_string(),
            "output.history_every=1000".to_string(),
        ],
    )
    .unwrap();
    let scene = Scene::new(&c);
    let mut st = rocksph::cpu::CpuStepper::new(&scene);
    let h = c.particles.spacing * c.particles.h_over_dx;
    let mut t = T {
        inner: &mut st,
        n: 0,
        id: 12702,
        h2: (2.0 * h).powi(2),
    };
    let r = rocksph::tools::run::run_case(&c, &mut t, &rocksph::driver::RunOptions::default());
    println!("{:?}", r.err());
}
