//! Independent lumped-mass check of the Galerkin vibration simulator (issue 3: "peak vibration
//! acceleration and the dynamic-displacement history must agree within 2 %" with an independent
//! lumped-mass simulation of the same physics, spans 3–500 m, speeds up to 10 m/s).
//!
//! Nothing here uses `hoistopt::sim` internals: only [`Profile`] (the commanded motion), the
//! [`RopeSystem`] parameter record and [`simulate_system`] / [`effective_settings`] (the system under
//! test). The physics is model.md §1–§3 and §5, re-derived below in material (Lagrangian) terms.
//!
//! # The lumped model
//!
//! **Material coordinate.** Every rope particle moves rigidly with the commanded speed `v = dl/dt` (x
//! down) plus its elastic displacement. Let `p` be the *unstretched* length of rope between a particle
//! and the car hitch: `p` is constant for a particle, the car hitch is `p = 0` and the sheave
//! departure point is `p = l(t)` (the sheave pays out / takes in unstretched rope at rate `v`: with
//! `u(0, t) = 0` the particle at the departure point moves at `v (1 + u_x)`, i.e. unstretched flux `v`).
//! The position of particle `p` (x down) is `y(p, t) = l(t) − p + u(l − p, t)`, its strain is
//! `ε = −∂y/∂p − 1 = u_x` and its strain rate `∂ε/∂t|_p = D(u_x)/Dt`. Model.md §3 then reads, per
//! particle, `rho ∂²y/∂t² = −∂N/∂p + rho g`, `N = EA (ε + eta ∂ε/∂t)`, and at the car (`p = 0`)
//! `m_e ÿ_car = m_e g + F − N(0) − c_car (ẏ_car − v)` (`ẏ_car − v = Du/Dt` at the car), with the
//! sheave condition `y(l(t), t) = 0`.
//!
//! **Discretisation.** Nodes `j = 0 … n−1` sit at fixed material coordinates `p_0 = 0` (the car) and
//! `p_j = j Δ`; element `e = 1 … n` joins node `e−1` (below) to node `e` (above), node `n` being the
//! sheave departure point (`y = 0`). Elements `1 … n−1` have the fixed unstretched length `Δ`; the top
//! element has the variable length `L_n(t) = l(t) − (n−1) Δ`, `dL_n/dt = v`. Strains:
//!
//! ```text
//! ε_e = (y_{e−1} − y_e)/Δ − 1,          ε̇_e = (ẏ_{e−1} − ẏ_e)/Δ                 (e < n)
//! ε_n = y_{n−1}/L_n − 1,                ε̇_n = ẏ_{n−1}/L_n − y_{n−1} v / L_n²      (top element)
//! N_e = EA (ε_e + eta ε̇_e)                                   (spring EA/L_e, dashpot EA eta/L_e)
//! ```
//!
//! Node masses are the rope halves of the adjacent elements, `M_j = rho (L_j + L_{j+1})/2`, and the car
//! node carries `M_0 = m_e(t) + rho L_1/2` with `m_e = m + rho_c (l_pit + l_top + H − l)` (model.md §1;
//! like the spec's car condition, the change of `m_e` exerts no thrust). Equations of motion:
//!
//! ```text
//! M_0 ÿ_0 = M_0 g + F − N_1 − c_car (ẏ_0 − v)
//! M_j ÿ_j = M_j g + N_j − N_{j+1} (+ R on the top node j = n−1)
//! ```
//!
//! The top node's cell ends at the middle of the top element, whose material coordinate moves at
//! `v/2`: rope of mass rate `rho v / 2` enters (down trip) or leaves (up trip) the cell with the
//! material velocity there, `(ẏ_{n−1} + v (1 + ε_n))/2` (linear in `p` along the element), so momentum
//! balance adds `R = rho v (v (1 + ε_n) − ẏ_{n−1}) / 4` — a correction of order `rho v² ε`, kept for
//! consistency.
//!
//! **Remeshing.** When the top element reaches `1.5 Δ` (down trip) a node is inserted at `p = n Δ`
//! with the material velocity interpolated linearly inside the top element. Its position is *not*
//! interpolated: a uniform split would leave the new node (mass `rho L_n / 2`) with equal tensions above
//! and below, i.e. an unbalanced force `≈ rho L_n (g − a) / 2` — a kick of order `rho g Δ` that, without
//! damping, rings for the rest of the trip and reaches the car as `≈ rho g Δ / m_e` of spurious
//! acceleration (several % of a_vib; seen in the first version of this test). Instead the two
//! sub-elements get the quasi-static strain gradient `∂ε/∂p = rho (g − a) / EA` (from
//! `∂N/∂p = rho (g − ÿ)`, `ÿ ≈ a`) about the element's mean strain, which conserves the total stretch and
//! balances both the new node and the old top node to first order. When the top element falls below
//! `0.4 Δ` (up trip) the top node is absorbed by the sheave and its two elements merge (the remaining
//! nodes keep their positions; the merged strain is the length-weighted average, which is the linear
//! strain field's value at the merged element's middle, so the new top node is again balanced). Both
//! operations leave local errors of order `rho Δ × (vibration acceleration)`, checked by the `Δ → Δ/2`
//! refinement below.
//!
//! **Time integration.** Classical RK4 with a fixed step, remeshing between steps. Stability: by
//! Gershgorin the largest element frequency is `ω_max ≤ 2.6 c / Δ` (`c = √(EA/rho)`, worst node: the top
//! node with `L_n = 0.4 Δ`), the Kelvin–Voigt dashpots make the stiffest eigenvalue
//! `|λ| ≈ max(ω_max, eta ω_max²)`, and the step is `h ≤ 2 / |λ|` (RK4's stability radius is about 2.8),
//! an integer fraction of the Galerkin step so both are sampled at the same instants.
//!
//! **Initial state.** Static equilibrium at the first landing (`v = a = 0`): `N_1 = M_0 g + F`,
//! `N_{e+1} = N_e + M_e g`, `y_n = 0`, `y_{e−1} = y_e + L_e (1 + N_e / EA)`. `N_e` equals the continuum
//! tension at the middle of element `e` and `N` is linear in `p`, so the midpoint rule makes the static
//! car stretch exact for any `Δ`.
//!
//! **Outputs (model.md §5, z up).** `a_vib = a − ÿ_0` (car acceleration `−ÿ_0` minus the commanded
//! `−a`), `d_dyn = −((y_0 − l) − δ_qs)` with `δ_qs = [(m_e (g − a) + F) l + rho (g − a) l²/2] / EA`.

// Node loops mirror the chain equations (j: node index into y, yd, masses and tensions together).
#![allow(clippy::needless_range_loop)]

use hoistopt::motion::{Jerks, Profile};
use hoistopt::problem::{ModelSettings, TravelDirection, G};
use hoistopt::sim::{effective_settings, simulate_system, RopeSystem, DEFAULT_RHO_INF};
use std::f64::consts::PI;

/// Agreement required by issue 3 between the simulator and an independent lumped-mass model [-]:
/// relative difference of the peak |a_vib|, and max |Δ d_dyn| over the trip relative to the peak |d_dyn|.
const AGREEMENT_REL: f64 = 0.02;

/// Commanded span kinematics in the x-down frame (model.md §2): span `l` \[m\], `v = dl/dt` [m/s],
/// `a = dv/dt` [m/s²].
#[derive(Debug, Clone, Copy)]
struct Span {
    l: f64,
    v: f64,
    a: f64,
}

/// Span kinematics of a trip, written out from model.md §2 (up: `l = l_top + H − s`, down:
/// `l = l_top + s`).
fn trip_span(sys: &RopeSystem, profile: &Profile, dir: TravelDirection, t: f64) -> Span {
    let k = profile.state(t);
    match dir {
        TravelDirection::Up => Span {
            l: sys.l_top + sys.travel - k.s,
            v: -k.v,
            a: -k.a,
        },
        TravelDirection::Down => Span {
            l: sys.l_top + k.s,
            v: k.v,
            a: k.a,
        },
    }
}

/// Top-element length at which a node is inserted, in units of `Δ` [-].
const SPLIT_AT: f64 = 1.5;
/// Top-element length below which the top node is absorbed by the sheave, in units of `Δ` [-].
const MERGE_BELOW: f64 = 0.4;
/// Gershgorin bound factor of the highest element frequency, `ω_max ≤ OMEGA_BOUND c / Δ` [-]
/// (top node with `L_n = 0.4 Δ`: `2 (1 + 2.5 + 1) / 1.4 = 6.43 = 2.54²`).
const OMEGA_BOUND: f64 = 2.6;
/// Largest `|λ h|` allowed for RK4 (stability radius about 2.8 on both axes) [-].
const RK4_LAMBDA_H: f64 = 2.0;

/// The lumped-mass chain (see the module documentation). `y`, `yd`: node positions \[m\] and velocities
/// [m/s], x down, node 0 = car.
struct Lumped {
    m: f64,
    rho: f64,
    ea: f64,
    eta: f64,
    rho_c: f64,
    /// `l_pit + l_top + H`: `l_c = l_full − l` \[m\].
    l_full: f64,
    f: f64,
    c_car: f64,
    /// Element length `Δ` \[m\].
    dl: f64,
    y: Vec<f64>,
    yd: Vec<f64>,
    // RK4 scratch
    k: [Vec<f64>; 8],
    ys: Vec<f64>,
    yds: Vec<f64>,
    acc: Vec<f64>,
}

impl Lumped {
    /// The chain in static equilibrium at span `l` \[m\] with element length `dl` \[m\].
    fn new_static(sys: &RopeSystem, dl: f64, l: f64) -> Lumped {
        let mut c = Lumped {
            m: sys.m,
            rho: sys.rho,
            ea: sys.ea,
            eta: sys.eta,
            rho_c: sys.rho_c,
            l_full: sys.l_pit + sys.l_top + sys.travel,
            f: sys.f,
            c_car: sys.c_car,
            dl,
            y: vec![],
            yd: vec![],
            k: Default::default(),
            ys: vec![],
            yds: vec![],
            acc: vec![],
        };
        let n = 1 + ((l / dl - (SPLIT_AT - 1.0)).floor().max(0.0) as usize);
        let len = |e: usize| if e < n { dl } else { l - (n - 1) as f64 * dl };
        // Element tensions from the car up, then positions from the sheave down.
        let mut tension = vec![0.0; n + 1];
        tension[1] = c.mass(0, n, l) * G + c.f;
        for e in 1..n {
            tension[e + 1] = tension[e] + c.mass(e, n, l) * G;
        }
        let mut y = vec![0.0; n + 1];
        for e in (1..=n).rev() {
            y[e - 1] = y[e] + len(e) * (1.0 + tension[e] / c.ea);
        }
        y.truncate(n);
        c.yd = vec![0.0; n];
        c.y = y;
        c
    }

    fn m_e(&self, l: f64) -> f64 {
        self.m + self.rho_c * (self.l_full - l)
    }

    fn top_len(&self, n: usize, l: f64) -> f64 {
        l - (n - 1) as f64 * self.dl
    }

    /// Lumped mass of node `j` of a chain of `n` nodes at span `l` \[kg\].
    fn mass(&self, j: usize, n: usize, l: f64) -> f64 {
        let len = |e: usize| if e < n { self.dl } else { self.top_len(n, l) };
        if j == 0 {
            self.m_e(l) + self.rho * len(1) / 2.0
        } else {
            self.rho * (len(j) + len(j + 1)) / 2.0
        }
    }

    /// Node accelerations `out = ÿ` of the state `(y, yd)` at span kinematics `sp`.
    fn accel(&self, sp: Span, y: &[f64], yd: &[f64], out: &mut [f64]) {
        let n = y.len();
        let (ea, eta, dl) = (self.ea, self.eta, self.dl);
        let lt = self.top_len(n, sp.l);
        // Tension of element e (1-based): between node e−1 and node e (node n = sheave).
        let tension = |e: usize| -> f64 {
            if e < n {
                let eps = (y[e - 1] - y[e]) / dl - 1.0;
                let deps = (yd[e - 1] - yd[e]) / dl;
                ea * (eps + eta * deps)
            } else {
                let eps = y[n - 1] / lt - 1.0;
                let deps = yd[n - 1] / lt - y[n - 1] * sp.v / (lt * lt);
                ea * (eps + eta * deps)
            }
        };
        let mut n_below = tension(1);
        let m0 = self.mass(0, n, sp.l);
        let mut force0 = m0 * G + self.f - n_below - self.c_car * (yd[0] - sp.v);
        if n == 1 {
            force0 += self.top_flux(sp, y, yd, lt);
        }
        out[0] = force0 / m0;
        for j in 1..n {
            let n_above = tension(j + 1);
            let mj = self.mass(j, n, sp.l);
            let mut fj = mj * G + n_below - n_above;
            if j == n - 1 {
                fj += self.top_flux(sp, y, yd, lt);
            }
            out[j] = fj / mj;
            n_below = n_above;
        }
    }

    /// Momentum flux `R` into the top node's cell [N] (module documentation).
    fn top_flux(&self, sp: Span, y: &[f64], yd: &[f64], lt: f64) -> f64 {
        let n = y.len();
        let w_sheave = y[n - 1] * sp.v / lt;
        self.rho * sp.v * (w_sheave - yd[n - 1]) / 4.0
    }

    /// One RK4 step from `t` to `t + h`, then remesh at `t + h`.
    fn step<K: Fn(f64) -> Span>(&mut self, t: f64, h: f64, kin: &K) {
        let n = self.y.len();
        let mut k = std::mem::take(&mut self.k);
        let mut ys = std::mem::take(&mut self.ys);
        let mut yds = std::mem::take(&mut self.yds);
        for v in k.iter_mut().chain([&mut ys, &mut yds]) {
            v.resize(n, 0.0);
        }
        let [k1y, k1v, k2y, k2v, k3y, k3v, k4y, k4v] = &mut k;
        let sph = kin(t + 0.5 * h);
        let sp4 = kin(t + h);
        k1y.copy_from_slice(&self.yd);
        self.accel(kin(t), &self.y, &self.yd, k1v);
        for j in 0..n {
            ys[j] = self.y[j] + 0.5 * h * k1y[j];
            yds[j] = self.yd[j] + 0.5 * h * k1v[j];
        }
        k2y.copy_from_slice(&yds);
        self.accel(sph, &ys, &yds, k2v);
        for j in 0..n {
            ys[j] = self.y[j] + 0.5 * h * k2y[j];
            yds[j] = self.yd[j] + 0.5 * h * k2v[j];
        }
        k3y.copy_from_slice(&yds);
        self.accel(sph, &ys, &yds, k3v);
        for j in 0..n {
            ys[j] = self.y[j] + h * k3y[j];
            yds[j] = self.yd[j] + h * k3v[j];
        }
        k4y.copy_from_slice(&yds);
        self.accel(sp4, &ys, &yds, k4v);
        for j in 0..n {
            self.y[j] += h / 6.0 * (k1y[j] + 2.0 * k2y[j] + 2.0 * k3y[j] + k4y[j]);
            self.yd[j] += h / 6.0 * (k1v[j] + 2.0 * k2v[j] + 2.0 * k3v[j] + k4v[j]);
        }
        self.k = k;
        self.ys = ys;
        self.yds = yds;
        self.remesh(sp4);
    }

    /// Insert or absorb the top node (module documentation).
    fn remesh(&mut self, sp: Span) {
        let n = self.y.len();
        let lt = self.top_len(n, sp.l);
        if lt >= SPLIT_AT * self.dl {
            let (dl, f) = (self.dl, self.dl / lt);
            let (yt, ydt) = (self.y[n - 1], self.yd[n - 1]);
            // Strain of the lower sub-element: the uniform strain shifted along the quasi-static
            // gradient dε/dp = rho (g − a) / EA from the element middle (p + L/2) to its own (p + Δ/2).
            let eps0 = yt / lt - 1.0;
            let grad = self.rho * (G - sp.a) / self.ea;
            let eps_lower = eps0 + grad * (dl - lt) / 2.0;
            self.y.push(yt - dl * (1.0 + eps_lower));
            self.yd.push(ydt * (1.0 - f) + yt * f * sp.v / lt);
        } else if n >= 2 && lt < MERGE_BELOW * self.dl {
            self.y.pop();
            self.yd.pop();
        }
    }

    /// Car acceleration `ÿ_0` (x down) of the current state at span kinematics `sp` [m/s²].
    fn car_accel(&mut self, sp: Span) -> f64 {
        let n = self.y.len();
        let mut out = std::mem::take(&mut self.acc);
        out.resize(n, 0.0);
        self.accel(sp, &self.y, &self.yd, &mut out);
        let a0 = out[0];
        self.acc = out;
        a0
    }

    /// Largest stable RK4 step for this chain \[s\] (module documentation).
    fn max_step(&self) -> f64 {
        let c = (self.ea / self.rho).sqrt();
        let w = OMEGA_BOUND * c / self.dl;
        RK4_LAMBDA_H / w.max(self.eta * w * w)
    }

    /// Quasi-static stretch `δ_qs` of model.md §5 \[m\].
    fn delta_qs(&self, sp: Span) -> f64 {
        let (l, a) = (sp.l, sp.a);
        ((self.m_e(l) * (G - a) + self.f) * l + self.rho * (G - a) * l * l / 2.0) / self.ea
    }
}

/// Output series of a lumped run, sampled at `t_k = k h_sample`.
struct LumpedSeries {
    a_vib: Vec<f64>,
    d_dyn: Vec<f64>,
}

/// Run the lumped model over the trip plus tail: `samples + 1` samples every `h_sample` seconds, each
/// split into `sub` RK4 steps (`sub` at least the stability minimum times `refine`).
fn run_lumped(
    sys: &RopeSystem,
    profile: &Profile,
    dir: TravelDirection,
    dl: f64,
    h_sample: f64,
    samples: usize,
    refine: usize,
) -> LumpedSeries {
    let kin = |t: f64| trip_span(sys, profile, dir, t);
    let sp0 = kin(0.0);
    let mut c = Lumped::new_static(sys, dl, sp0.l);
    let sub = (h_sample / c.max_step()).ceil() as usize * refine;
    let h = h_sample / sub as f64;
    let mut out = LumpedSeries {
        a_vib: Vec::with_capacity(samples + 1),
        d_dyn: Vec::with_capacity(samples + 1),
    };
    let mut record = |c: &mut Lumped, sp: Span| {
        out.a_vib.push(sp.a - c.car_accel(sp));
        out.d_dyn.push(-((c.y[0] - sp.l) - c.delta_qs(sp)));
    };
    record(&mut c, sp0);
    for k in 0..samples {
        let t0 = k as f64 * h_sample;
        for s in 0..sub {
            c.step(t0 + s as f64 * h, h, &kin);
        }
        record(&mut c, kin((k + 1) as f64 * h_sample));
    }
    out
}

fn peak(x: &[f64]) -> f64 {
    x.iter().fold(0.0f64, |m, v| m.max(v.abs()))
}

/// Comparison figures: peaks of both models and the relative errors.
#[derive(Debug)]
struct Comparison {
    peak_sim: f64,
    peak_lumped: f64,
    peak_err: f64,
    hist_err: f64,
}

fn compare(sim_avib: &[f64], sim_d: &[f64], lum: &LumpedSeries) -> Comparison {
    assert_eq!(sim_avib.len(), lum.a_vib.len());
    let (ps, pl) = (peak(sim_avib), peak(&lum.a_vib));
    let dmax = peak(&lum.d_dyn);
    let hist = sim_d
        .iter()
        .zip(&lum.d_dyn)
        .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
    Comparison {
        peak_sim: ps,
        peak_lumped: pl,
        peak_err: (ps - pl).abs() / pl,
        hist_err: hist / dmax,
    }
}

/// One comparison case: the system, the profile and the direction.
struct Case {
    name: &'static str,
    sys: RopeSystem,
    profile: Profile,
    dir: TravelDirection,
}

/// Seed-like per-rope system (brief: 108 m, l_top 5 m, 390 kg, 0.58 kg/m, 6 MN, F = 333 N,
/// rho_c = rho); `l_pit` 2 m as in problems/seed-108m.toml.
fn seed_sys(eta: f64, c_car: f64, l_top: f64) -> RopeSystem {
    RopeSystem {
        m: 390.0,
        rho: 0.58,
        ea: 6e6,
        eta,
        rho_c: 0.58,
        travel: 108.0,
        l_top,
        l_pit: 2.0,
        f: 333.0,
        c_car,
    }
}

fn seed_profile() -> Profile {
    Profile::new(108.0, 6.0, 1.0, Jerks::uniform(0.5)).unwrap()
}

/// 500 m travel at 10 m/s (1.2 m/s², 1 m/s³), otherwise seed-like.
fn tall_sys(eta: f64) -> RopeSystem {
    RopeSystem {
        travel: 500.0,
        ..seed_sys(eta, 0.0, 5.0)
    }
}

fn tall_profile() -> Profile {
    Profile::new(500.0, 10.0, 1.2, Jerks::uniform(1.0)).unwrap()
}

/// Element length of the lumped reference \[m\]: 1 m, or 4 m with Kelvin–Voigt damping. With `eta > 0`
/// the dashpots set the RK4 step (`h ∝ Δ²`, cost `∝ Δ⁻³`) and the vibration dies within a second, so
/// 4 m already changes no figure by more than 0.05 % against 2 m; undamped trips ring to the end and
/// the lumped chain's own discretisation error accumulates as phase (undamped seed up trip: d_dyn
/// history 4.4 % off the simulator at 4 m, 0.08–0.6 % at 2 m and 1 m; undamped 3 m span up trip: 2 m
/// and 1 m differ by 1.2 % in history). [`lumped_reference_is_converged`] checks the choice.
fn lumped_dl(sys: &RopeSystem) -> f64 {
    if sys.eta > 0.0 {
        4.0
    } else {
        1.0
    }
}

/// The system under test exactly as `simulate` runs it: default settings (N = 8, h = 0.002 s,
/// tail 2 s) through `simulate`'s automatic step rule, spectral radius [`DEFAULT_RHO_INF`].
fn run_sim(case: &Case) -> (ModelSettings, Vec<f64>, Vec<f64>) {
    let eff = effective_settings(&case.sys, &case.profile, &ModelSettings::default());
    let r = simulate_system(&case.sys, &case.profile, case.dir, &eff, DEFAULT_RHO_INF).unwrap();
    (eff, r.series.car_accel_vib, r.series.disp_dyn)
}

/// Run the system under test and the lumped model (element length `dl`, RK4 step refined by `refine`)
/// on the same sample grid and compare.
fn run_case(case: &Case, dl: f64, refine: usize) -> (Comparison, ModelSettings) {
    let (eff, avib, ddyn) = run_sim(case);
    let lum = run_lumped(
        &case.sys,
        &case.profile,
        case.dir,
        dl,
        eff.time_step,
        avib.len() - 1,
        refine,
    );
    (compare(&avib, &ddyn, &lum), eff)
}

/// Assert issue 3's 2 % agreement on every case (figures in the panic message).
fn assert_agree(cases: &[Case]) {
    let mut report = String::new();
    let mut ok = true;
    for case in cases {
        let (c, eff) = run_case(case, lumped_dl(&case.sys), 1);
        report += &format!(
            "{}: h = {:.3e} s, peak |a_vib| sim {:.5} lumped {:.5} ({:.3} %), d_dyn history {:.3} %\n",
            case.name,
            eff.time_step,
            c.peak_sim,
            c.peak_lumped,
            100.0 * c.peak_err,
            100.0 * c.hist_err
        );
        ok &= c.peak_err < AGREEMENT_REL && c.hist_err < AGREEMENT_REL;
    }
    println!("{report}");
    assert!(ok, "disagreement beyond 2 %:\n{report}");
}

fn case(name: &'static str, sys: RopeSystem, profile: Profile, dir: TravelDirection) -> Case {
    Case {
        name,
        sys,
        profile,
        dir,
    }
}

/// Static car stretch of the lumped chain equals model.md §6.2's closed form
/// `[(m_e g + F) l + rho g l²/2] / EA`: the element tensions are the continuum tension at the element
/// middles and the midpoint rule integrates the linear tension exactly, so only rounding remains
/// (1e-12 relative: a few hundred additions of O(1e-16) relative rounding).
#[test]
fn lumped_static_stretch_is_exact() {
    const STATIC_REL_TOL: f64 = 1e-12;
    let sys = tall_sys(0.003);
    for (l, dl) in [
        (3.0, 4.0),
        (5.0, 2.0),
        (113.0, 2.0),
        (505.0, 4.0),
        (505.0, 0.7),
    ] {
        let c = Lumped::new_static(&sys, dl, l);
        let m_e = sys.m + sys.rho_c * (sys.l_pit + sys.l_top + sys.travel - l);
        let exact = ((m_e * G + sys.f) * l + sys.rho * G * l * l / 2.0) / sys.ea;
        let got = c.y[0] - l;
        assert!(
            ((got - exact) / exact).abs() < STATIC_REL_TOL,
            "l = {l}, Δ = {dl}: {got} vs {exact}"
        );
        // And the outputs start at rest: d_dyn(0) = 0.
        let sp = Span { l, v: 0.0, a: 0.0 };
        assert!((got - c.delta_qs(sp)).abs() < STATIC_REL_TOL * exact);
    }
}

/// Root of `β tan β = r` in `(k π, k π + π/2)` by bisection.
fn beta_root(r: f64, k: usize) -> f64 {
    let (mut lo, mut hi) = (k as f64 * PI + 1e-12, k as f64 * PI + PI / 2.0 - 1e-12);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if mid * mid.tan() < r {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// Fixed length (no motion, no damping): the car released with the continuum mode shape
/// `sin(β x / l)` (x from the sheave) oscillates at `ω = β c / l`, `β tan β = rho l / m_e`
/// (model.md §6.1). With `Δ = l / 50` the chain's dispersion error `(β Δ / l)² / 24` is below 2e-4 for
/// the second mode; tolerance 0.1 %. The frequency is measured from a least-squares fit of 40
/// zero crossings of the car displacement.
#[test]
fn lumped_fixed_length_frequencies_match_transcendental_roots() {
    const FREQ_REL_TOL: f64 = 1e-3;
    let c_wave = (6e6f64 / 0.58).sqrt();
    for l in [5.0, 100.0, 500.0] {
        for ratio in [0.01, 1.0, 2.0] {
            for mode in 0..2 {
                let sys = RopeSystem {
                    m: 0.58 * l / ratio,
                    rho_c: 0.0,
                    ..seed_sys(0.0, 0.0, l)
                };
                let beta = beta_root(ratio, mode);
                let w_exact = beta * c_wave / l;
                let dl = l / 50.0;
                let mut c = Lumped::new_static(&sys, dl, l);
                let y_static = c.y.clone();
                let amp = 1e-3;
                for (j, y) in c.y.iter_mut().enumerate() {
                    let x = l - j as f64 * dl;
                    *y += amp * (beta * x / l).sin();
                }
                let kin = |_t: f64| Span { l, v: 0.0, a: 0.0 };
                let h = c.max_step().min(2.0 * PI / w_exact / 200.0);
                let mut crossings = vec![];
                let (mut t, mut prev) = (0.0, c.y[0] - y_static[0]);
                while crossings.len() < 40 {
                    c.step(t, h, &kin);
                    t += h;
                    let d = c.y[0] - y_static[0];
                    if (d > 0.0) != (prev > 0.0) {
                        crossings.push(t - h * d / (d - prev));
                    }
                    prev = d;
                }
                let n = crossings.len() as f64;
                let (mi, mt) = ((n - 1.0) / 2.0, crossings.iter().sum::<f64>() / n);
                let (mut sxy, mut sxx) = (0.0, 0.0);
                for (i, tc) in crossings.iter().enumerate() {
                    sxy += (i as f64 - mi) * (tc - mt);
                    sxx += (i as f64 - mi).powi(2);
                }
                let w = PI / (sxy / sxx);
                assert!(
                    (w / w_exact - 1.0).abs() < FREQ_REL_TOL,
                    "l = {l}, ratio {ratio}, mode {}: {w} vs {w_exact}",
                    mode + 1
                );
            }
        }
    }
}

fn seed_cases() -> Vec<Case> {
    use TravelDirection::{Down, Up};
    vec![
        case(
            "seed up, eta 3 ms",
            seed_sys(0.003, 0.0, 5.0),
            seed_profile(),
            Up,
        ),
        case(
            "seed down, eta 3 ms",
            seed_sys(0.003, 0.0, 5.0),
            seed_profile(),
            Down,
        ),
        case(
            "seed up, undamped",
            seed_sys(0.0, 0.0, 5.0),
            seed_profile(),
            Up,
        ),
        case(
            "seed down, undamped",
            seed_sys(0.0, 0.0, 5.0),
            seed_profile(),
            Down,
        ),
        case(
            "seed up, car damper 2000 N s/m only",
            seed_sys(0.0, 2000.0, 5.0),
            seed_profile(),
            Up,
        ),
    ]
}

fn short_span_cases() -> Vec<Case> {
    use TravelDirection::{Down, Up};
    vec![
        case(
            "3 m span up, eta 3 ms",
            seed_sys(0.003, 0.0, 3.0),
            seed_profile(),
            Up,
        ),
        case(
            "3 m span down, eta 3 ms",
            seed_sys(0.003, 0.0, 3.0),
            seed_profile(),
            Down,
        ),
        case(
            "3 m span up, undamped",
            seed_sys(0.0, 0.0, 3.0),
            seed_profile(),
            Up,
        ),
        case(
            "3 m span down, undamped",
            seed_sys(0.0, 0.0, 3.0),
            seed_profile(),
            Down,
        ),
    ]
}

fn tall_cases() -> Vec<Case> {
    use TravelDirection::{Down, Up};
    vec![
        case("500 m up, eta 3 ms", tall_sys(0.003), tall_profile(), Up),
        case(
            "500 m down, eta 3 ms",
            tall_sys(0.003),
            tall_profile(),
            Down,
        ),
        case("500 m down, undamped", tall_sys(0.0), tall_profile(), Down),
    ]
}

/// The failing case: 500 m, 10 m/s, undamped, up.
fn tall_up_undamped() -> Case {
    case(
        "500 m up, undamped",
        tall_sys(0.0),
        tall_profile(),
        TravelDirection::Up,
    )
}

/// Issue 3: peak |a_vib| and the d_dyn history within 2 % of the lumped model (seed-like system:
/// 108 m, 6 m/s, l_top 5 m), with rope damping, without any damping, and with a car damper only.
#[test]
fn simulator_agrees_with_lumped_model_on_seed_cases() {
    assert_agree(&seed_cases());
}

/// Issue 3: the same on the shortest span of the range (3 m top span), up and down, with and without
/// rope damping.
#[test]
fn simulator_agrees_with_lumped_model_on_short_span() {
    assert_agree(&short_span_cases());
}

/// Issue 3: the same on 500 m travel at 10 m/s (damped up and down, undamped down; the undamped up
/// trip is [`simulator_agrees_with_lumped_model_on_500m_undamped_up`]).
#[test]
fn simulator_agrees_with_lumped_model_on_500m() {
    assert_agree(&tall_cases());
}

/// 500 m, 10 m/s, undamped, up: the hardest case. The peak is set in the tail at the top landing
/// (l = 5 m, t ≈ 59.3–59.6 s) by the undamped higher rope modes (second mode at 5 m ≈ 320 Hz), which
/// the shortening span pumps. With the first-mode step rule alone (h = 5.14e-4 s) the simulator's peak
/// was 4.558 m/s², 4.2 % below the lumped model, whose peak converges slowly here: Δ = 4 m 4.273,
/// Δ = 2 m 4.473 / 4.612 / 4.620 (RK4 step ×1/×2/×4), Δ = 1 m 4.654 / 4.717 / 4.728, Δ = 0.5 m (×2)
/// 4.757. The step rule now also resolves a lightly damped second mode (24 steps per period at
/// l_top, `hoistopt::sim::SECOND_MODE_STEPS_PER_PERIOD`); this test holds it to 2 % of the Δ = 1 m,
/// ×2 lumped run (within 0.6 % of the finest lumped value).
#[test]
fn simulator_agrees_with_lumped_model_on_500m_undamped_up() {
    let case = tall_up_undamped();
    // Measured: step 1.295e-4 s, peak 4.7391 (sim) vs 4.7305 (lumped), history error 0.07 %.
    let (c, _) = run_case(&case, 1.0, 2);
    assert!(
        c.peak_err < AGREEMENT_REL && c.hist_err < AGREEMENT_REL,
        "{c:?}"
    );
}

/// Diagnosis of the failing case (slow, ~30 s): the simulator refined to N = 16 and a quarter of its
/// step agrees with the refined lumped model (Δ = 1 m, RK4 step ×2) within 2 % on the same sample
/// grid, so the defaults, not the physics, are the cause.
#[test]
#[ignore = "slow diagnosis (~30 s in release)"]
fn diagnose_500m_undamped_up() {
    let case = tall_up_undamped();
    let eff = effective_settings(&case.sys, &case.profile, &ModelSettings::default());
    let fine = ModelSettings {
        modes: 16,
        time_step: eff.time_step / 4.0,
        ..eff
    };
    let r = simulate_system(&case.sys, &case.profile, case.dir, &fine, DEFAULT_RHO_INF).unwrap();
    let lum = run_lumped(
        &case.sys,
        &case.profile,
        case.dir,
        1.0,
        fine.time_step,
        r.series.len() - 1,
        2,
    );
    let c = compare(&r.series.car_accel_vib, &r.series.disp_dyn, &lum);
    assert!(
        c.peak_err < AGREEMENT_REL && c.hist_err < AGREEMENT_REL,
        "{c:?}"
    );
}

/// The lumped reference is converged at the committed settings: halving `Δ` or halving the RK4 step
/// changes neither the peak |a_vib| nor the d_dyn history (max difference relative to the peak
/// |d_dyn|) by more than 1 % — half of issue 3's 2 % budget — on every committed case.
#[test]
#[ignore = "slow convergence check (~40 s in release)"]
fn lumped_reference_is_converged() {
    const LUMPED_SELF_TOL: f64 = 0.01;
    let mut report = String::new();
    let mut ok = true;
    for case in seed_cases()
        .into_iter()
        .chain(short_span_cases())
        .chain(tall_cases())
    {
        let (eff, avib, _) = run_sim(&case);
        let samples = avib.len() - 1;
        let dl = lumped_dl(&case.sys);
        let run = |dl: f64, r: usize| {
            run_lumped(
                &case.sys,
                &case.profile,
                case.dir,
                dl,
                eff.time_step,
                samples,
                r,
            )
        };
        let base = run(dl, 1);
        for (label, other) in [("Δ/2", run(dl / 2.0, 1)), ("h/2", run(dl, 2))] {
            let c = compare(&other.a_vib, &other.d_dyn, &base);
            report += &format!(
                "{} {label}: peak {:.5} -> {:.5} ({:.3} %), history {:.3} %\n",
                case.name,
                c.peak_lumped,
                c.peak_sim,
                100.0 * c.peak_err,
                100.0 * c.hist_err
            );
            ok &= c.peak_err < LUMPED_SELF_TOL && c.hist_err < LUMPED_SELF_TOL;
        }
    }
    println!("{report}");
    assert!(ok, "lumped model not converged:\n{report}");
}
