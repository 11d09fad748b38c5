//! Independent lumped-mass check of the Galerkin vibration simulator: peak vibration acceleration and
//! the dynamic-displacement history against an independent lumped-mass simulation of the same physics,
//! spans 3–500 m, speeds up to 10 m/s (docs/model.md §6.6), and a two-chain extension with the
//! counterweight side and the drive (docs/model.md §8, second part of this file).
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

use hoistopt::assess::simulate;
use hoistopt::motion::{Jerks, Profile};
use hoistopt::problem::Problem;
use hoistopt::problem::{ModelSettings, TravelDirection, G};
use hoistopt::sim::{effective_settings, simulate_system, RopeSystem, DEFAULT_RHO_INF};
use std::f64::consts::PI;

/// Agreement the simulator must reach with the lumped-mass model, at most [-]: relative difference of
/// the peak |a_vib|, and max |Δ d_dyn| over the trip relative to the peak |d_dyn|. Each case below holds
/// a tighter tolerance, about 3x what it shows.
const AGREEMENT_REL: f64 = 0.02;

/// Smallest per-case tolerance [-]: the simulator's own discretisation changes no peak by more than
/// 0.01 % between `N = 8` and `N = 16..24` (`src/sim` module doc), so agreement figures below that are
/// not a property to hold at 3x.
const AGREEMENT_FLOOR: f64 = 1e-4;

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
    /// Observed peak and history errors [-] (simulator at its default settings through the step rule
    /// against the lumped chain at [`lumped_dl`]); the tolerances are 3x these, at least
    /// [`AGREEMENT_FLOOR`].
    seen: (f64, f64),
}

impl Case {
    /// Tolerances `(peak, history)` of this case [-].
    fn tol(&self) -> (f64, f64) {
        let t = |x: f64| (3.0 * x).clamp(AGREEMENT_FLOOR, AGREEMENT_REL);
        (t(self.seen.0), t(self.seen.1))
    }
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
    let eff = effective_settings(
        &hoistopt::sim::ModeCache::new(),
        &case.sys,
        &case.profile,
        &ModelSettings::default(),
    );
    let r = simulate_system(
        &hoistopt::sim::ModeCache::new(),
        &case.sys,
        &case.profile,
        case.dir,
        &eff,
        DEFAULT_RHO_INF,
    )
    .unwrap();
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

/// Assert each case's agreement (figures in the panic message).
fn assert_agree(cases: &[Case]) {
    let mut report = String::new();
    let mut ok = true;
    for case in cases {
        let (c, eff) = run_case(case, lumped_dl(&case.sys), 1);
        let (tp, th) = case.tol();
        report += &format!(
            "{}: h = {:.3e} s, peak |a_vib| sim {:.5} lumped {:.5} ({:.2e}, tol {tp:.1e}), d_dyn history {:.2e} (tol {th:.1e})\n",
            case.name,
            eff.time_step,
            c.peak_sim,
            c.peak_lumped,
            c.peak_err,
            c.hist_err
        );
        ok &= c.peak_err < tp && c.hist_err < th;
    }
    println!("{report}");
    assert!(ok, "disagreement beyond tolerance:\n{report}");
}

fn case(
    name: &'static str,
    sys: RopeSystem,
    profile: Profile,
    dir: TravelDirection,
    seen: (f64, f64),
) -> Case {
    Case {
        name,
        sys,
        profile,
        dir,
        seen,
    }
}

/// Static car stretch of the lumped chain equals model.md §6.2's closed form
/// `[(m_e g + F) l + rho g l²/2] / EA`: the element tensions are the continuum tension at the element
/// middles and the midpoint rule integrates the linear tension exactly, so only rounding remains
/// (a few hundred additions of O(1e-16) relative rounding: observed at most 1.0e-13 relative;
/// tolerance 3e-13).
#[test]
fn lumped_static_stretch_is_exact() {
    const STATIC_REL_TOL: f64 = 3e-13;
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
/// the second mode (observed at most 2.7e-4, second mode; tolerance 8e-4). The frequency is measured
/// from a least-squares fit of 40 zero crossings of the car displacement.
#[test]
fn lumped_fixed_length_frequencies_match_transcendental_roots() {
    const FREQ_REL_TOL: f64 = 8e-4;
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
            (4.78e-05, 2.29e-04),
        ),
        case(
            "seed down, eta 3 ms",
            seed_sys(0.003, 0.0, 5.0),
            seed_profile(),
            Down,
            (3.37e-05, 1.93e-04),
        ),
        case(
            "seed up, undamped",
            seed_sys(0.0, 0.0, 5.0),
            seed_profile(),
            Up,
            (1.46e-03, 2.02e-03),
        ),
        case(
            "seed down, undamped",
            seed_sys(0.0, 0.0, 5.0),
            seed_profile(),
            Down,
            (1.04e-04, 7.04e-05),
        ),
        case(
            "seed up, car damper 2000 N s/m only",
            seed_sys(0.0, 2000.0, 5.0),
            seed_profile(),
            Up,
            (3.52e-06, 6.55e-06),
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
            (2.36e-06, 1.80e-04),
        ),
        case(
            "3 m span down, eta 3 ms",
            seed_sys(0.003, 0.0, 3.0),
            seed_profile(),
            Down,
            (1.79e-05, 1.96e-04),
        ),
        case(
            "3 m span up, undamped",
            seed_sys(0.0, 0.0, 3.0),
            seed_profile(),
            Up,
            (2.39e-03, 4.99e-03),
        ),
        case(
            "3 m span down, undamped",
            seed_sys(0.0, 0.0, 3.0),
            seed_profile(),
            Down,
            (1.48e-05, 1.44e-04),
        ),
    ]
}

fn tall_cases() -> Vec<Case> {
    use TravelDirection::{Down, Up};
    vec![
        case(
            "500 m up, eta 3 ms",
            tall_sys(0.003),
            tall_profile(),
            Up,
            (2.13e-06, 9.92e-05),
        ),
        case(
            "500 m down, eta 3 ms",
            tall_sys(0.003),
            tall_profile(),
            Down,
            (4.09e-06, 4.99e-05),
        ),
        case(
            "500 m down, undamped",
            tall_sys(0.0),
            tall_profile(),
            Down,
            (2.24e-04, 7.75e-05),
        ),
    ]
}

/// The failing case: 500 m, 10 m/s, undamped, up.
fn tall_up_undamped() -> Case {
    case(
        "500 m up, undamped",
        tall_sys(0.0),
        tall_profile(),
        TravelDirection::Up,
        (1.82e-03, 7.00e-04),
    )
}

/// Peak |a_vib| and the d_dyn history against the lumped model (seed-like system:
/// 108 m, 6 m/s, l_top 5 m), with rope damping, without any damping, and with a car damper only.
#[test]
fn simulator_agrees_with_lumped_model_on_seed_cases() {
    assert_agree(&seed_cases());
}

/// The same on the shortest span of the range (3 m top span), up and down, with and without
/// rope damping.
#[test]
fn simulator_agrees_with_lumped_model_on_short_span() {
    assert_agree(&short_span_cases());
}

/// The same on 500 m travel at 10 m/s (damped up and down, undamped down; the undamped up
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
    // Observed: step 1.295e-4 s, peak 4.7391 (sim) vs 4.7305 (lumped), history error 0.07 %.
    let (c, _) = run_case(&case, 1.0, 2);
    let (tp, th) = case.tol();
    assert!(c.peak_err < tp && c.hist_err < th, "{c:?}");
}

/// Diagnosis of the failing case (slow, ~30 s): the simulator refined to N = 16 and a quarter of its
/// step agrees with the refined lumped model (Δ = 1 m, RK4 step ×2) within 2 % on the same sample
/// grid, so the defaults, not the physics, are the cause.
#[test]
#[ignore = "slow diagnosis (~30 s in release)"]
fn diagnose_500m_undamped_up() {
    let case = tall_up_undamped();
    let eff = effective_settings(
        &hoistopt::sim::ModeCache::new(),
        &case.sys,
        &case.profile,
        &ModelSettings::default(),
    );
    let fine = ModelSettings {
        modes: 16,
        time_step: eff.time_step / 4.0,
        ..eff
    };
    let r = simulate_system(
        &hoistopt::sim::ModeCache::new(),
        &case.sys,
        &case.profile,
        case.dir,
        &fine,
        DEFAULT_RHO_INF,
    )
    .unwrap();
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
/// |d_dyn|) by more than 1 % — half of the 2 % agreement budget — on every committed case.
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

// =================================================================================================
// Two chains on one sheave: the counterweight side and the drive (docs/model.md §8)
// =================================================================================================
//
// Each span is a chain as above, in its own material coordinate `p` (unstretched rope measured from
// its end mass) and its own x-down frame, hanging from one sheave. The sheave is re-derived here in
// the same material terms, independently of the Galerkin form of §8.4:
//
// **Rim and departure points.** `w` is the rope paid out to the car side beyond the command (taken in
// from the counterweight side), `δ = e sin(θ + φ_e)`, `θ = s / R`, the downward displacement of both
// departure points by the runout. The departure point of the car span is the material point
// `p = l + w`, that of the counterweight span `p = l_w − w`, both at height `y = δ`: the top element of
// each chain has the unstretched length `L = l + w − (n−1)Δ` (car) or `L = l_w − w − (n−1)Δ`, changing at
// `V = v + ẇ` (car) or `V = v_w − ẇ`. Its strain is `ε = (y_{n−1} − δ)/L − 1`, its strain rate
// `ε̇ = (ẏ_{n−1} − δ̇)/L − (y_{n−1} − δ) V / L²`, and the material at the departure point moves at
// `u_dep = δ̇ + V (1 + ε)` (from `y(p_dep(t), t) = δ`, `∂y/∂p = −(1 + ε)`).
//
// **Departure tension.** The upper half of the top element (mass `rho L / 2`) moves with the departure
// material, acceleration `V̇ (1 + ε) + V ε̇ + δ̈`; it gains rope from the sheave at `u_dep` (no momentum
// jump) and hands `rho V / 2` of it per second to the top node's cell at the element middle, where the
// material moves at `(ẏ_{n−1} + u_dep)/2`. Its momentum balance gives the tension at the departure point
//
//   N_dep = N_top + R + rho (L/2) (g − V̇ (1 + ε) − V ε̇ − δ̈),    R = rho V (u_dep − ẏ_{n−1}) / 4,
//
// the same `R` the top node's cell receives. (Without this half-element the rim would miss
// `rho g L / 2` of rope weight, which jumps at every remesh and would kick the sheave.) At rest
// `N_dep = (m_e + rho l) g + F` exactly, as the continuum.
//
// **Rim.** Per rope, `m_s (a + ẅ) = N_dep,c − N_dep,w + F_m` with `F_m = F_ff − K_p ẇ − K_i w + F_r` and
// the feed-forward `F_ff = m_s a − [M_c*(g − a) + F] + [M_w*(g − a_w) + F_w]` of §8.3 (a control law:
// the drive computes it from the command). `V̇ = a + ẅ` (car), `a_w − ẅ` (counterweight), so `ẅ`
// appears on both sides and is solved for explicitly:
//
//   (m_s + rho L_c (1+ε_c)/2 + rho L_w (1+ε_w)/2) ẅ = −m_s a + N'_c − N'_w + F_m,
//   N'_c = N_top,c + R_c + rho (L_c/2)(g − a (1+ε_c) − V_c ε̇_c − δ̈),   N'_w likewise with a_w.
//
// A locked sheave keeps `w = ẇ = 0`. Remeshing and the static initial state are those of the single
// chain, measured from the departure point at `y = δ(0)`. Outputs: `a_vib = a − ÿ_0` (car, z up, which
// includes `ẅ + δ̈`), both departure tensions and their ratio.

use nalgebra::DMatrix;

/// One span's end of the two-chain model, per rope.
#[derive(Debug, Clone, Copy)]
struct SpanEnd {
    /// End mass without hanging compensation rope (`m` or `m_w`) \[kg\].
    m: f64,
    /// Span at which no compensation rope would hang below the end mass: `m_e = m + rho_c (l_ref − l)`
    /// (`l_pit + l_top + H` car side, `l_pit + l_wtop + H` counterweight side) \[m\].
    l_ref: f64,
    /// Tension-device pull on this branch \[N\].
    f: f64,
    /// Damper on the end mass relative to its commanded motion [N s/m].
    c: f64,
}

/// The sheave of the two-chain model.
#[derive(Debug, Clone, Copy)]
enum Sheave {
    /// The rim follows the command exactly (`w ≡ 0`).
    Locked,
    /// PI speed loop with gains `K_p` [N s/m] and `K_i` [N/m] per rope.
    Loop { k_p: f64, k_i: f64 },
}

/// One torque-ripple harmonic as a rim force per rope.
#[derive(Debug, Clone, Copy)]
struct Harmonic {
    /// Order per sheave revolution [-].
    order: f64,
    /// Rim-force amplitude per rope \[N\].
    amp: f64,
    /// Phase \[rad\].
    phase: f64,
}

/// Per-rope parameters of the two-chain model.
#[derive(Debug, Clone)]
struct TwoSystem {
    /// Rope linear density [kg/m], axial stiffness \[N\], loss time \[s\], compensation density [kg/m].
    rho: f64,
    ea: f64,
    eta: f64,
    rho_c: f64,
    /// Gravity [m/s²] (0 in the linear checks).
    g: f64,
    /// Travel \[m\], car span at the top landing \[m\], counterweight span at its top \[m\].
    travel: f64,
    l_top: f64,
    l_wtop: f64,
    car: SpanEnd,
    cwt: SpanEnd,
    /// Reflected sheave mass `J / (n R²)` \[kg\].
    m_s: f64,
    sheave: Sheave,
    /// Sheave pitch radius \[m\], runout \[m\] and its phase \[rad\].
    radius: f64,
    ecc: f64,
    ecc_phase: f64,
    ripple: Vec<Harmonic>,
}

/// Drive-side commanded quantities at one instant.
#[derive(Debug, Clone, Copy)]
struct DriveKin {
    /// `δ` \[m\], `δ̇` [m/s], `δ̈` [m/s²] (down).
    d: f64,
    dd: f64,
    ddd: f64,
    /// Ripple rim force `F_r` \[N\] and feed-forward `F_ff` \[N\].
    f_r: f64,
    f_ff: f64,
}

/// Commanded kinematics of both spans and the drive.
#[derive(Debug, Clone, Copy)]
struct TwoKin {
    car: Span,
    cwt: Span,
    drive: DriveKin,
}

impl TwoSystem {
    fn m_e(&self, end: &SpanEnd, l: f64) -> f64 {
        end.m + self.rho_c * (end.l_ref - l)
    }

    /// Rigid-system mass of a span `M* = m_e + rho l` \[kg\].
    fn m_star(&self, end: &SpanEnd, l: f64) -> f64 {
        self.m_e(end, l) + self.rho * l
    }

    /// Commanded kinematics at `t` (docs/model.md §2, §8.1, §8.3).
    fn kin(&self, profile: &Profile, dir: TravelDirection, t: f64) -> TwoKin {
        let k = profile.state(t);
        let car = match dir {
            TravelDirection::Up => Span {
                l: self.l_top + self.travel - k.s,
                v: -k.v,
                a: -k.a,
            },
            TravelDirection::Down => Span {
                l: self.l_top + k.s,
                v: k.v,
                a: k.a,
            },
        };
        self.kin_at(car, k.s, k.v, k.a)
    }

    /// Kinematics from the car span and the commanded travel `s` \[m\], `ṡ` [m/s], `s̈` [m/s²].
    fn kin_at(&self, car: Span, s: f64, sd: f64, sdd: f64) -> TwoKin {
        let cwt = Span {
            l: self.l_top + self.travel + self.l_wtop - car.l,
            v: -car.v,
            a: -car.a,
        };
        let r = self.radius;
        let (th, thd, thdd) = (s / r, sd / r, sdd / r);
        let (sn, cs) = (th + self.ecc_phase).sin_cos();
        let f_r = self
            .ripple
            .iter()
            .map(|h| h.amp * (h.order * th + h.phase).sin())
            .sum();
        let g = self.g;
        let f_ff = self.m_s * car.a - (self.m_star(&self.car, car.l) * (g - car.a) + self.car.f)
            + (self.m_star(&self.cwt, cwt.l) * (g - cwt.a) + self.cwt.f);
        TwoKin {
            car,
            cwt,
            drive: DriveKin {
                d: self.ecc * sn,
                dd: self.ecc * cs * thd,
                ddd: -self.ecc * sn * thd * thd + self.ecc * cs * thdd,
                f_r,
                f_ff,
            },
        }
    }

    /// Loop gains of docs/model.md §8.3 from the bandwidth `f_b` \[Hz\] and damping `ζ_b` [-], with
    /// `M_tot = m_s + M_c* + M_w*` at the departure span `l0` (car side) \[m\].
    fn speed_loop(&self, l0: f64, f_b: f64, zeta: f64) -> Sheave {
        let lw0 = self.l_top + self.travel + self.l_wtop - l0;
        let m_tot = self.m_s + self.m_star(&self.car, l0) + self.m_star(&self.cwt, lw0);
        let wb = 2.0 * PI * f_b;
        Sheave::Loop {
            k_p: 2.0 * zeta * m_tot * wb,
            k_i: m_tot * wb * wb,
        }
    }
}

/// The top element of a chain (module comment above).
#[derive(Debug, Clone, Copy)]
struct Top {
    /// Unstretched length `L` \[m\], its rate `V` [m/s].
    len: f64,
    vel: f64,
    /// Strain `ε` and elastic strain rate `ε̇` [-, 1/s].
    eps: f64,
    deps: f64,
    /// Tension of the top element `N_top` \[N\].
    n_top: f64,
    /// Material velocity at the departure point `u_dep` [m/s].
    u_dep: f64,
    /// Momentum flux `R` \[N\].
    flux: f64,
}

/// Chain of one span: nodes `0 … n−1` (0 = end mass), positions \[m\] and velocities [m/s], x down.
#[derive(Debug, Clone)]
struct Chain {
    end: SpanEnd,
    n: usize,
}

/// The two-chain model with its state `x = (y_car, y_cwt, w)`, `xd` = their rates.
struct TwoChain {
    sys: TwoSystem,
    /// Element length `Δ` \[m\].
    dl: f64,
    car: Chain,
    cwt: Chain,
    x: Vec<f64>,
    xd: Vec<f64>,
    /// RK4 buffers and an acceleration buffer for the outputs.
    scratch: Vec<Vec<f64>>,
    acc: Vec<f64>,
    /// The rim's force once the drive is off (an emergency stop); `None`: the sheave of
    /// [`TwoSystem::sheave`].
    rim: Option<RimForce>,
    /// End masses at the actual span `l ± w` (the stop, where `w` reaches metres) instead of the
    /// commanded `l`.
    actual_span: bool,
}

/// The rim's force per rope with the drive switched off (docs/model.md §11.2).
#[derive(Debug, Clone, Copy, PartialEq)]
enum RimForce {
    /// This force on the rim \[N\] (0: free sheave; `∓F_b`: the brake sliding).
    Force(f64),
    /// The brake holds the rim: `ẅ = 0`.
    Held,
}

/// Everything the derivative evaluation yields besides the accelerations.
#[derive(Debug, Clone, Copy)]
struct TwoOut {
    /// Car acceleration `ÿ_0` (x down) [m/s²].
    car_acc: f64,
    /// Departure tensions per rope \[N\].
    n_car: f64,
    n_cwt: f64,
    /// Rim force per rope that keeps `ẅ = 0` at this state \[N\] (what a holding brake supplies).
    hold: f64,
}

impl TwoChain {
    /// Both chains in static equilibrium at the commanded state `k` (velocities and accelerations
    /// ignored), rim at `w = 0`, element length `dl` \[m\].
    fn new_static(sys: &TwoSystem, dl: f64, k: &TwoKin) -> TwoChain {
        let mut x = vec![];
        let mut nodes = [0usize; 2];
        for (side, (end, l)) in [(sys.car, k.car.l), (sys.cwt, k.cwt.l)]
            .into_iter()
            .enumerate()
        {
            let n = 1 + ((l / dl - (SPLIT_AT - 1.0)).floor().max(0.0) as usize);
            let len = |e: usize| if e < n { dl } else { l - (n - 1) as f64 * dl };
            let mass = |j: usize| {
                if j == 0 {
                    sys.m_e(&end, l) + sys.rho * len(1) / 2.0
                } else {
                    sys.rho * (len(j) + len(j + 1)) / 2.0
                }
            };
            let mut tension = vec![0.0; n + 1];
            tension[1] = mass(0) * sys.g + end.f;
            for e in 1..n {
                tension[e + 1] = tension[e] + mass(e) * sys.g;
            }
            let mut y = vec![0.0; n + 1];
            y[n] = k.drive.d;
            for e in (1..=n).rev() {
                y[e - 1] = y[e] + len(e) * (1.0 + tension[e] / sys.ea);
            }
            y.truncate(n);
            x.extend(y);
            nodes[side] = n;
        }
        x.push(0.0);
        let xd = vec![0.0; x.len()];
        TwoChain {
            sys: sys.clone(),
            dl,
            car: Chain {
                end: sys.car,
                n: nodes[0],
            },
            cwt: Chain {
                end: sys.cwt,
                n: nodes[1],
            },
            x,
            xd,
            scratch: vec![],
            acc: vec![],
            rim: None,
            actual_span: false,
        }
    }

    /// The rim coordinate `w` \[m\].
    fn w(&self) -> f64 {
        self.x[self.car.n + self.cwt.n]
    }

    /// Top element of a chain with node states `y`, `yd`, commanded span `sp`, rim pay-out `ws`
    /// (`+w` car, `−w` counterweight) and its rate `wsd`.
    fn top(&self, y: &[f64], yd: &[f64], sp: Span, ws: f64, wsd: f64, dr: &DriveKin) -> Top {
        let s = &self.sys;
        let n = y.len();
        let len = sp.l + ws - (n - 1) as f64 * self.dl;
        let vel = sp.v + wsd;
        let rel = y[n - 1] - dr.d;
        let eps = rel / len - 1.0;
        let deps = (yd[n - 1] - dr.dd) / len - rel * vel / (len * len);
        let u_dep = dr.dd + vel * (1.0 + eps);
        Top {
            len,
            vel,
            eps,
            deps,
            n_top: s.ea * (eps + s.eta * deps),
            u_dep,
            flux: s.rho * vel * (u_dep - yd[n - 1]) / 4.0,
        }
    }

    /// Lumped mass of node `j` of a chain of `n` nodes with top-element length `top_len` \[kg\].
    fn node_mass(&self, end: &SpanEnd, l: f64, n: usize, top_len: f64, j: usize) -> f64 {
        let s = &self.sys;
        let len = |e: usize| if e < n { self.dl } else { top_len };
        if j == 0 {
            s.m_e(end, l) + s.rho * len(1) / 2.0
        } else {
            s.rho * (len(j) + len(j + 1)) / 2.0
        }
    }

    /// Node accelerations `out` of one chain.
    fn chain_accel(
        &self,
        end: &SpanEnd,
        sp: Span,
        y: &[f64],
        yd: &[f64],
        top: &Top,
        out: &mut [f64],
    ) {
        let s = &self.sys;
        let n = y.len();
        let dl = self.dl;
        let mass = |j: usize| self.node_mass(end, sp.l, n, top.len, j);
        let tension = |e: usize| -> f64 {
            if e < n {
                let eps = (y[e - 1] - y[e]) / dl - 1.0;
                let deps = (yd[e - 1] - yd[e]) / dl;
                s.ea * (eps + s.eta * deps)
            } else {
                top.n_top
            }
        };
        let mut n_below = tension(1);
        let m0 = mass(0);
        let mut f0 = m0 * s.g + end.f - n_below - end.c * (yd[0] - sp.v);
        if n == 1 {
            f0 += top.flux;
        }
        out[0] = f0 / m0;
        for j in 1..n {
            let n_above = tension(j + 1);
            let mj = mass(j);
            let mut fj = mj * s.g + n_below - n_above;
            if j == n - 1 {
                fj += top.flux;
            }
            out[j] = fj / mj;
            n_below = n_above;
        }
    }

    /// Accelerations `acc` of the state `(x, xd)` at commanded kinematics `k`, and the outputs.
    fn accel(&self, k: &TwoKin, x: &[f64], xd: &[f64], acc: &mut [f64]) -> TwoOut {
        let s = &self.sys;
        let (nc, nw) = (self.car.n, self.cwt.n);
        let (w, wd) = (x[nc + nw], xd[nc + nw]);
        let dr = &k.drive;
        let (yc, yw) = (&x[..nc], &x[nc..nc + nw]);
        let (ydc, ydw) = (&xd[..nc], &xd[nc..nc + nw]);
        let tc = self.top(yc, ydc, k.car, w, wd, dr);
        let tw = self.top(yw, ydw, k.cwt, -w, -wd, dr);
        let (ac, rest) = acc.split_at_mut(nc);
        let (aw, ar) = rest.split_at_mut(nw);
        let (spc, spw) = if self.actual_span {
            (
                Span {
                    l: k.car.l + w,
                    ..k.car
                },
                Span {
                    l: k.cwt.l - w,
                    ..k.cwt
                },
            )
        } else {
            (k.car, k.cwt)
        };
        self.chain_accel(&self.car.end, spc, yc, ydc, &tc, ac);
        self.chain_accel(&self.cwt.end, spw, yw, ydw, &tw, aw);
        // N' of the module comment: the departure tension without its ẅ term.
        let n_part = |t: &Top, a: f64| {
            t.n_top
                + t.flux
                + s.rho * t.len / 2.0 * (s.g - a * (1.0 + t.eps) - t.vel * t.deps - dr.ddd)
        };
        let (npc, npw) = (n_part(&tc, k.car.a), n_part(&tw, k.cwt.a));
        let (hc, hw) = (
            s.rho * tc.len / 2.0 * (1.0 + tc.eps),
            s.rho * tw.len / 2.0 * (1.0 + tw.eps),
        );
        let wdd = match (self.rim, s.sheave) {
            (Some(RimForce::Held), _) | (None, Sheave::Locked) => 0.0,
            (Some(RimForce::Force(f_m)), _) => {
                (-s.m_s * k.car.a + npc - npw + f_m) / (s.m_s + hc + hw)
            }
            (None, Sheave::Loop { k_p, k_i }) => {
                let f_m = dr.f_ff - k_p * wd - k_i * w + dr.f_r;
                (-s.m_s * k.car.a + npc - npw + f_m) / (s.m_s + hc + hw)
            }
        };
        ar[0] = wdd;
        TwoOut {
            car_acc: ac[0],
            n_car: npc - hc * wdd,
            n_cwt: npw + hw * wdd,
            hold: s.m_s * k.car.a - npc + npw,
        }
    }

    /// Largest stable RK4 step \[s\]: the element bound of the single chain, and the rim on the loop
    /// spring, the two stiffest top elements and the loop damping.
    fn max_step(&self) -> f64 {
        let s = &self.sys;
        let c = (s.ea / s.rho).sqrt();
        let w = OMEGA_BOUND * c / self.dl;
        let mut lam = w.max(s.eta * w * w);
        if let Sheave::Loop { k_p, k_i } = s.sheave {
            let k_top = 2.0 * s.ea / (MERGE_BELOW * self.dl);
            let w_rim = ((k_i + k_top) / s.m_s).sqrt();
            lam = lam.max(w_rim).max((k_p + s.eta * k_top) / s.m_s);
        }
        RK4_LAMBDA_H / lam
    }

    /// One RK4 step from `t` to `t + h` (kinematics from `kin`), then remesh.
    fn step<K: Fn(f64) -> TwoKin>(&mut self, t: f64, h: f64, kin: &K) {
        let m = self.x.len();
        let mut b = std::mem::take(&mut self.scratch);
        b.resize(10, vec![]);
        for v in b.iter_mut() {
            v.resize(m, 0.0);
        }
        let [k1x, k1v, k2x, k2v, k3x, k3v, k4x, k4v, xs, vs] = &mut b[..] else {
            unreachable!()
        };
        let (k0, kh, k4) = (kin(t), kin(t + 0.5 * h), kin(t + h));
        k1x.copy_from_slice(&self.xd);
        self.accel(&k0, &self.x, &self.xd, k1v);
        for i in 0..m {
            xs[i] = self.x[i] + 0.5 * h * k1x[i];
            vs[i] = self.xd[i] + 0.5 * h * k1v[i];
        }
        k2x.copy_from_slice(vs);
        self.accel(&kh, xs, vs, k2v);
        for i in 0..m {
            xs[i] = self.x[i] + 0.5 * h * k2x[i];
            vs[i] = self.xd[i] + 0.5 * h * k2v[i];
        }
        k3x.copy_from_slice(vs);
        self.accel(&kh, xs, vs, k3v);
        for i in 0..m {
            xs[i] = self.x[i] + h * k3x[i];
            vs[i] = self.xd[i] + h * k3v[i];
        }
        k4x.copy_from_slice(vs);
        self.accel(&k4, xs, vs, k4v);
        for i in 0..m {
            self.x[i] += h / 6.0 * (k1x[i] + 2.0 * k2x[i] + 2.0 * k3x[i] + k4x[i]);
            self.xd[i] += h / 6.0 * (k1v[i] + 2.0 * k2v[i] + 2.0 * k3v[i] + k4v[i]);
        }
        self.scratch = b;
        self.remesh(&k4);
    }

    /// Insert or absorb the top node of each chain (as [`Lumped::remesh`], from the departure point at
    /// `y = δ` with the span `l ± w`).
    fn remesh(&mut self, k: &TwoKin) {
        let (w, wd) = (self.w(), self.xd[self.car.n + self.cwt.n]);
        for side in 0..2 {
            let (off, n, sp, ws, wsd) = if side == 0 {
                (0, self.car.n, k.car, w, wd)
            } else {
                (self.car.n, self.cwt.n, k.cwt, -w, -wd)
            };
            let y = &self.x[off..off + n];
            let yd = &self.xd[off..off + n];
            let top = self.top(y, yd, sp, ws, wsd, &k.drive);
            let (yt, ydt) = (y[n - 1], yd[n - 1]);
            if top.len >= SPLIT_AT * self.dl {
                let f = self.dl / top.len;
                let grad = self.sys.rho * (self.sys.g - sp.a) / self.sys.ea;
                let eps_lower = top.eps + grad * (self.dl - top.len) / 2.0;
                self.x.insert(off + n, yt - self.dl * (1.0 + eps_lower));
                self.xd.insert(off + n, ydt * (1.0 - f) + top.u_dep * f);
                if side == 0 {
                    self.car.n += 1;
                } else {
                    self.cwt.n += 1;
                }
            } else if n >= 2 && top.len < MERGE_BELOW * self.dl {
                self.x.remove(off + n - 1);
                self.xd.remove(off + n - 1);
                if side == 0 {
                    self.car.n -= 1;
                } else {
                    self.cwt.n -= 1;
                }
            }
        }
    }

    /// Tops of both chains of the state `(x, xd)` at kinematics `k`.
    fn tops(&self, k: &TwoKin, x: &[f64], xd: &[f64]) -> [Top; 2] {
        let (nc, nw) = (self.car.n, self.cwt.n);
        let (w, wd) = (x[nc + nw], xd[nc + nw]);
        [
            self.top(&x[..nc], &xd[..nc], k.car, w, wd, &k.drive),
            self.top(&x[nc..nc + nw], &xd[nc..nc + nw], k.cwt, -w, -wd, &k.drive),
        ]
    }

    /// Inertia of every coordinate of the current state: node masses, then the rim's
    /// `m_s + rho L_c (1+ε_c)/2 + rho L_w (1+ε_w)/2` \[kg\].
    fn masses(&self, k: &TwoKin) -> Vec<f64> {
        let [tc, tw] = self.tops(k, &self.x, &self.xd);
        let s = &self.sys;
        let mut m: Vec<f64> = (0..self.car.n)
            .map(|j| self.node_mass(&self.car.end, k.car.l, self.car.n, tc.len, j))
            .collect();
        m.extend(
            (0..self.cwt.n).map(|j| self.node_mass(&self.cwt.end, k.cwt.l, self.cwt.n, tw.len, j)),
        );
        m.push(
            s.m_s + s.rho * tc.len / 2.0 * (1.0 + tc.eps) + s.rho * tw.len / 2.0 * (1.0 + tw.eps),
        );
        m
    }

    /// Mechanical energy of the current state \[J\] for a system without gravity and tension devices
    /// (`g = F = F_w = 0`, so no potential but the strain and the loop spring): kinetic energy of the
    /// nodes, of the upper top half-elements (moving at `u_dep`) and of the rim, strain energy
    /// `EA L ε² / 2` of every element, loop spring `K_i w² / 2`.
    fn energy(&self, k: &TwoKin) -> f64 {
        let s = &self.sys;
        let tops = self.tops(k, &self.x, &self.xd);
        let (nc, nw) = (self.car.n, self.cwt.n);
        let w = self.x[nc + nw];
        let mut e = 0.0;
        for (side, (chain, sp)) in [(&self.car, k.car), (&self.cwt, k.cwt)]
            .into_iter()
            .enumerate()
        {
            let off = if side == 0 { 0 } else { nc };
            let (y, yd) = (&self.x[off..off + chain.n], &self.xd[off..off + chain.n]);
            let t = &tops[side];
            for j in 0..chain.n {
                e += 0.5 * self.node_mass(&chain.end, sp.l, chain.n, t.len, j) * yd[j] * yd[j];
            }
            for el in 1..chain.n {
                let eps = (y[el - 1] - y[el]) / self.dl - 1.0;
                e += 0.5 * s.ea * self.dl * eps * eps;
            }
            e += 0.5 * s.ea * t.len * t.eps * t.eps + 0.25 * s.rho * t.len * t.u_dep * t.u_dep;
        }
        let wd = self.xd[nc + nw];
        e += 0.5 * s.m_s * wd * wd;
        if let Sheave::Loop { k_i, .. } = s.sheave {
            e += 0.5 * k_i * w * w;
        }
        e
    }

    /// Outputs of the current state at commanded kinematics `k`.
    fn outputs(&mut self, k: &TwoKin) -> TwoOut {
        let mut acc = std::mem::take(&mut self.acc);
        acc.resize(self.x.len(), 0.0);
        let o = self.accel(k, &self.x, &self.xd, &mut acc);
        self.acc = acc;
        o
    }
}

/// Sampled outputs of a two-chain run.
#[derive(Debug, Default)]
struct TwoSeries {
    /// Car vibration acceleration `a_vib` (z up) [m/s²].
    a_vib: Vec<f64>,
    /// Departure tensions per rope \[N\].
    n_car: Vec<f64>,
    n_cwt: Vec<f64>,
    /// Rim displacement `w` \[m\].
    w: Vec<f64>,
}

impl TwoSeries {
    fn max_traction_ratio(&self) -> f64 {
        self.n_car
            .iter()
            .zip(&self.n_cwt)
            .fold(0.0f64, |m, (a, b)| m.max((a / b).max(b / a)))
    }
}

/// Run the two-chain model over the sample times `ts` (increasing, `ts[0] = 0`), each interval split
/// into RK4 steps of at most the stable step divided by `refine`.
fn run_two(
    sys: &TwoSystem,
    profile: &Profile,
    dir: TravelDirection,
    dl: f64,
    ts: &[f64],
    refine: usize,
) -> TwoSeries {
    let kin = |t: f64| sys.kin(profile, dir, t);
    let mut c = TwoChain::new_static(sys, dl, &kin(0.0));
    let h_max = c.max_step() / refine as f64;
    let mut out = TwoSeries::default();
    let mut record = |c: &mut TwoChain, t: f64| {
        let k = kin(t);
        let o = c.outputs(&k);
        out.a_vib.push(k.car.a - o.car_acc);
        out.n_car.push(o.n_car);
        out.n_cwt.push(o.n_cwt);
        out.w.push(c.w());
    };
    record(&mut c, ts[0]);
    for win in ts.windows(2) {
        let (t0, t1) = (win[0], win[1]);
        let sub = ((t1 - t0) / h_max).ceil().max(1.0) as usize;
        let h = (t1 - t0) / sub as f64;
        for s in 0..sub {
            c.step(t0 + s as f64 * h, h, &kin);
        }
        record(&mut c, t1);
    }
    out
}

/// Top impedance of a string of length `l` \[m\] with an end mass `m` \[kg\] at angular frequency `w`
/// [rad/s] (docs/model.md §8.7.2): dynamic tension at the top per unit top displacement [N/m].
fn top_impedance(w: f64, l: f64, m: f64, rho: f64, ea: f64) -> f64 {
    let k = w * (rho / ea).sqrt();
    let t = (k * l).tan();
    ea * k * (ea * k * t + m * w * w) / (ea * k - m * w * w * t)
}

/// The lowest `count` roots [Hz] of the fixed-length frequency equation of docs/model.md §8.7.2,
/// `m_s ω² − K_i + Z(ω; l, m) + Z(ω; l_w, m_w) = 0`, by bisection between the poles of `Z` (the natural
/// frequencies of each span with its top held, `β tan β = rho l / m`): the left side increases between
/// consecutive poles (a lossless driving-point impedance) from −∞ to +∞, so each interval, and
/// `[0, first pole)`, holds exactly one root.
#[allow(clippy::too_many_arguments)]
fn frequency_equation_roots(
    l: f64,
    m: f64,
    lw: f64,
    mw: f64,
    m_s: f64,
    k_i: f64,
    rho: f64,
    ea: f64,
    count: usize,
) -> Vec<f64> {
    let c = (ea / rho).sqrt();
    let mut poles: Vec<f64> = (0..count)
        .flat_map(|k| {
            [
                beta_root(rho * l / m, k) * c / l,
                beta_root(rho * lw / mw, k) * c / lw,
            ]
        })
        .collect();
    poles.sort_by(f64::total_cmp);
    let d = |w: f64| {
        m_s * w * w - k_i + top_impedance(w, l, m, rho, ea) + top_impedance(w, lw, mw, rho, ea)
    };
    let mut roots = vec![];
    let mut lo_pole = 0.0;
    for &p in poles.iter().take(count) {
        let (mut lo, mut hi) = (lo_pole * (1.0 + 1e-12) + 1e-9, p * (1.0 - 1e-12));
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if d(mid) < 0.0 {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        roots.push(0.5 * (lo + hi) / (2.0 * PI));
        lo_pole = p;
    }
    roots
}

/// The fixed-length example of docs/model.md §8.7.2 as a two-chain system without gravity (the chain
/// is then linear about its unstretched rest state): `EA` 6 MN, `rho` 0.58 kg/m, spans 60 and 56 m, end
/// masses 420 and 360 kg, `m_s` 61 kg, `K_i` 5e5 N/m, `K_p` 0, no damping.
fn example_872() -> (TwoSystem, TwoKin) {
    let sys = TwoSystem {
        rho: 0.58,
        ea: 6e6,
        eta: 0.0,
        rho_c: 0.0,
        g: 0.0,
        travel: 100.0,
        l_top: 5.0,
        l_wtop: 11.0,
        car: SpanEnd {
            m: 420.0,
            l_ref: 0.0,
            f: 0.0,
            c: 0.0,
        },
        cwt: SpanEnd {
            m: 360.0,
            l_ref: 0.0,
            f: 0.0,
            c: 0.0,
        },
        m_s: 61.0,
        sheave: Sheave::Loop { k_p: 0.0, k_i: 5e5 },
        radius: 0.32,
        ecc: 0.0,
        ecc_phase: 0.0,
        ripple: vec![],
    };
    let k = sys.kin_at(
        Span {
            l: 60.0,
            v: 0.0,
            a: 0.0,
        },
        0.0,
        0.0,
        0.0,
    );
    assert_eq!(k.cwt.l, 56.0);
    (sys, k)
}

/// docs/model.md §8.7.2: the published roots 2.10464, 2.59521, 14.382 Hz, (1) from the frequency
/// equation solved by bisection here, to the printed digits, and (2) from an eigen-analysis of the
/// two-chain model itself: its position Jacobian `J = ∂ẍ/∂x` at rest, by central differences of the
/// model's own force evaluation, gives the stiffness `K = −diag(M) J`, which must be symmetric
/// (reciprocal rim–rope coupling: observed asymmetry 1e-9 relative), and `ω² = eig(M^−½ K M^−½)`.
/// With `Δ = 0.25 m` the chain's dispersion error is `(k Δ)²/24`, at most 3e-6 for the rim mode
/// (wavelength 224 m). Observed relative errors against the bisection roots: 6.0e-8, 1.3e-7, 7.9e-7
/// (and 7.8e-6 for the fourth root, 27.757 Hz, the car span's second mode); tolerance 2.5e-6 on the
/// three published roots.
#[test]
fn two_chain_fixed_length_frequencies_match_frequency_equation() {
    // Bisection roots against the published five/six digits (rounding: half a unit in the last digit).
    let published = [2.10464, 2.59521, 14.382];
    let roots = frequency_equation_roots(60.0, 420.0, 56.0, 360.0, 61.0, 5e5, 0.58, 6e6, 4);
    for (r, p) in roots.iter().zip(published) {
        let half_ulp = if p > 10.0 { 5e-4 } else { 5e-6 };
        assert!((r - p).abs() <= half_ulp, "root {r} Hz vs published {p} Hz");
    }
    // The two-chain model's own linearisation.
    let (sys, k) = example_872();
    let c = TwoChain::new_static(&sys, 0.25, &k);
    let m = c.x.len();
    let mass = c.masses(&k);
    let mut jac = DMatrix::<f64>::zeros(m, m);
    let (mut ap, mut am) = (vec![0.0; m], vec![0.0; m]);
    const FD_STEP_M: f64 = 1e-6;
    for i in 0..m {
        let mut x = c.x.clone();
        x[i] += FD_STEP_M;
        c.accel(&k, &x, &c.xd, &mut ap);
        x[i] -= 2.0 * FD_STEP_M;
        c.accel(&k, &x, &c.xd, &mut am);
        for r in 0..m {
            jac[(r, i)] = (ap[r] - am[r]) / (2.0 * FD_STEP_M);
        }
    }
    let stiff = DMatrix::from_fn(m, m, |r, i| -mass[r] * jac[(r, i)]);
    let scale = stiff.amax();
    let asym = (&stiff - stiff.transpose()).amax() / scale;
    // Observed 2e-10 (finite-difference rounding); symmetric to 1e-8.
    assert!(asym < 1e-8, "stiffness asymmetry {asym:e}");
    let a = DMatrix::from_fn(m, m, |r, i| {
        0.5 * (stiff[(r, i)] + stiff[(i, r)]) / (mass[r] * mass[i]).sqrt()
    });
    let mut w2: Vec<f64> = a.symmetric_eigen().eigenvalues.iter().copied().collect();
    w2.sort_by(f64::total_cmp);
    let freqs: Vec<f64> = w2.iter().take(4).map(|x| x.sqrt() / (2.0 * PI)).collect();
    let errs: Vec<f64> = freqs
        .iter()
        .zip(&roots)
        .map(|(f, r)| (f / r - 1.0).abs())
        .collect();
    println!(
        "two-chain eigen-analysis {freqs:?} Hz, bisection {roots:?} Hz, relative errors {errs:?}"
    );
    const EIGEN_REL_TOL: f64 = 2.5e-6;
    assert!(
        errs.iter().take(3).all(|&e| e < EIGEN_REL_TOL),
        "eigen {freqs:?} vs bisection {roots:?}: {errs:?}"
    );
}

/// Seed-like two-chain system per rope (6 ropes): car as [`seed_sys`] (390 kg, `F` the car branch's
/// half of a 2000 N device pull), counterweight `P + 0.45 Q` = 1340 + 450 kg, `l_wtop` 4 m, `J` 60 kg m²
/// on `R` 0.32 m (`m_s = 97.66 kg`), with the given sheave, runout `e` \[m\] and rope loss time \[s\].
fn seed_two(eta: f64, sheave: Option<(f64, f64)>, ecc: f64, ripple: Vec<Harmonic>) -> TwoSystem {
    let n = 6.0;
    let (l_pit, l_top, l_wtop, travel) = (2.0, 5.0, 4.0, 108.0);
    let mut sys = TwoSystem {
        rho: 0.58,
        ea: 6e6,
        eta,
        rho_c: 0.58,
        g: G,
        travel,
        l_top,
        l_wtop,
        car: SpanEnd {
            m: 390.0,
            l_ref: l_pit + l_top + travel,
            f: 1000.0 / n,
            c: 0.0,
        },
        cwt: SpanEnd {
            m: (800.0 + 540.0 + 0.45 * 1000.0) / n,
            l_ref: l_pit + l_wtop + travel,
            f: 1000.0 / n,
            c: 0.0,
        },
        m_s: 60.0 / (n * 0.32 * 0.32),
        sheave: Sheave::Locked,
        radius: 0.32,
        ecc,
        ecc_phase: 0.5,
        ripple,
    };
    if let Some((f_b, zeta)) = sheave {
        // Loop gains from the up-trip departure (car at the bottom).
        sys.sheave = sys.speed_loop(l_top + travel, f_b, zeta);
    }
    sys
}

/// docs/model.md §8.7.3 for the two-chain model: at rest (any span, runout phase giving `δ(0) ≠ 0`,
/// compensation rope and tension device on both branches) every node and the rim are in equilibrium,
/// each departure tension is `(m_e + rho l) g + F` of its side and each end mass hangs at its span's
/// closed-form static stretch `[(m_e g + F) l + rho g l²/2] / EA` below the departure point. Exact up
/// to rounding (the element tensions are the continuum's at the element middles and the top
/// half-element completes the rope weight). What remains is the rounding of strains taken from
/// positions of size `l`: `ε_mach l / Δ`, which scales a tension error as `EA ε_mach l / Δ`, a node
/// acceleration as `EA ε_mach l / (rho Δ²)` (1.3e-7 m/s² for the 112 m counterweight span at Δ = 1 m)
/// and a stretch, summed over `l / Δ` elements, as `ε_mach l √(l / Δ)`. Observed worst: tension
/// 0.07, stretch 0.42, acceleration 0.51 of these scales; tolerance 1.5 of them.
#[test]
fn two_chain_static_equilibrium() {
    const ROUNDING_FACTOR: f64 = 1.5;
    let sys = seed_two(0.003, Some((3.0, 0.7)), 5e-5, vec![]);
    let mut worst = [0.0f64; 3];
    for (l, dl) in [(5.0, 1.0), (60.0, 1.0), (113.0, 4.0), (113.0, 0.7)] {
        let k = sys.kin_at(Span { l, v: 0.0, a: 0.0 }, 0.0, 0.0, 0.0);
        let mut c = TwoChain::new_static(&sys, dl, &k);
        let o = c.outputs(&k);
        let amax = c.acc.iter().fold(0.0f64, |m, a| m.max(a.abs()));
        let scale = sys.ea * f64::EPSILON * k.car.l.max(k.cwt.l) / (sys.rho * dl * dl);
        worst[2] = worst[2].max(amax / scale);
        assert!(
            amax < ROUNDING_FACTOR * scale,
            "l = {l}, Δ = {dl}: max |acc| {amax:e} against the rounding scale {scale:e}"
        );
        for (side, (end, sp, n_dep, y0)) in [
            (sys.car, k.car, o.n_car, c.x[0]),
            (sys.cwt, k.cwt, o.n_cwt, c.x[c.car.n]),
        ]
        .into_iter()
        .enumerate()
        {
            let m_e = sys.m_e(&end, sp.l);
            let exact_n = (m_e + sys.rho * sp.l) * G + end.f;
            let en = (n_dep - exact_n).abs() / (sys.ea * f64::EPSILON * sp.l / dl);
            let exact_s = ((m_e * G + end.f) * sp.l + sys.rho * G * sp.l * sp.l / 2.0) / sys.ea;
            let es = (y0 - k.drive.d - sp.l - exact_s).abs()
                / (f64::EPSILON * sp.l * (sp.l / dl).sqrt());
            worst[0] = worst[0].max(en);
            worst[1] = worst[1].max(es);
            assert!(
                en < ROUNDING_FACTOR,
                "side {side}, l = {l}: N {n_dep} vs {exact_n}"
            );
            assert!(
                es < ROUNDING_FACTOR,
                "side {side}, l = {l}: stretch error {es} scales"
            );
        }
    }
    println!(
        "static, in rounding scales: tension {:.2}, stretch {:.2}, acceleration {:.2}",
        worst[0], worst[1], worst[2]
    );
}

/// docs/model.md §8.7.5 for the two-chain model: fixed length, no damping, `K_p = 0`, no runout or
/// ripple, no gravity or tension device (so the energy has no potential terms but strain and the loop
/// spring), released from a smooth state (the whole system shifted with the rim by `w_0`, car side down
/// and counterweight side up, plus a car-side mode-like shape of `2 w_0`): the total energy of both
/// chains, the rim and the loop spring stays constant over 5 s (about 10 periods of the lowest mode).
/// The model is nonlinear only through the moving departure points (the rope crossing the sheave
/// carries its strain energy, and the rim feels `N_top`, the linear part of `−∂U/∂w`), so the relative
/// drift must be first order in the amplitude and vanish with it: observed 4.92e-6 at `w_0` = 1 mm and
/// 2.39e-6 at 0.5 mm (ratio 2.06; RK4 at a quarter of its stable step adds nothing visible).
/// Tolerances: drift 1.5e-5 at 1 mm, ratio within 2 ± 0.2.
#[test]
fn two_chain_energy_is_conserved_at_fixed_length() {
    const ENERGY_REL_TOL: f64 = 1.5e-5;
    const RATIO_TOL: f64 = 0.2;
    let drift = |w0: f64| {
        let (sys, k) = example_872();
        let dl = 1.0;
        let mut c = TwoChain::new_static(&sys, dl, &k);
        let (nc, nw) = (c.car.n, c.cwt.n);
        for j in 0..nc {
            let x = 60.0 - j as f64 * dl;
            c.x[j] += w0 + 2.0 * w0 * (0.3 * x / 60.0).sin();
        }
        for j in nc..nc + nw {
            c.x[j] -= w0;
        }
        c.x[nc + nw] = w0;
        let e0 = c.energy(&k);
        let h = c.max_step() / 4.0;
        let kin = |_t: f64| k;
        let (mut t, mut drift) = (0.0, 0.0f64);
        while t < 5.0 {
            c.step(t, h, &kin);
            t += h;
            drift = drift.max((c.energy(&k) / e0 - 1.0).abs());
        }
        drift
    };
    let (d1, d2) = (drift(1e-3), drift(0.5e-3));
    println!(
        "energy drift {d1:e} at 1 mm, {d2:e} at 0.5 mm (ratio {:.3})",
        d1 / d2
    );
    assert!(d1 < ENERGY_REL_TOL, "energy drift {d1:e}");
    assert!(
        (d1 / d2 - 2.0).abs() < RATIO_TOL,
        "drift not first order: {d1:e}, {d2:e}"
    );
}

/// docs/model.md §8.7.1 for the two-chain model. (1) With the sheave held (`w ≡ 0`) its car chain is
/// the single chain above: stepped side by side with the same steps over the seed trip, up and down,
/// the car accelerations agree to rounding (observed 1.4e-13 up, 1.7e-13 down of the peak; tolerance 5e-13). (Run on
/// different sample grids, the two can differ by 1e-6 where a span crosses a remesh threshold exactly
/// at a sample instant and rounding decides the step of the remesh.) (2) A speed loop of very high
/// bandwidth (100 Hz) converges to the held sheave: on the seed up trip with rope damping the peak
/// `a_vib` moves by 2.2e-4 relative, its history by 2.1e-3 of the peak and the maximum traction ratio
/// by 5.3e-7 (rim compliance `1 / K_i` of 3e-9 m/N, peak `w` 9e-8 m); tolerances 7e-4, 6.5e-3, 1.6e-6.
#[test]
fn two_chain_locked_sheave_reproduces_single_chain() {
    const SAME_CHAIN_TOL: f64 = 5e-13;
    let sys1 = seed_sys(0.003, 0.0, 5.0);
    let profile = seed_profile();
    let mut two = seed_two(0.003, None, 0.0, vec![]);
    two.car.f = sys1.f;
    let dl = 4.0;
    for dir in [TravelDirection::Up, TravelDirection::Down] {
        let kin1 = |t: f64| trip_span(&sys1, &profile, dir, t);
        let kin2 = |t: f64| two.kin(&profile, dir, t);
        let mut c1 = Lumped::new_static(&sys1, dl, kin1(0.0).l);
        let mut c2 = TwoChain::new_static(&two, dl, &kin2(0.0));
        let h = c1.max_step();
        let (mut t, mut diff, mut pk) = (0.0, 0.0f64, 0.0f64);
        while t < 28.0 {
            c1.step(t, h, &kin1);
            c2.step(t, h, &kin2);
            t += h;
            let a1 = c1.car_accel(kin1(t));
            let a2 = c2.outputs(&kin2(t)).car_acc;
            diff = diff.max((a1 - a2).abs());
            pk = pk.max((kin1(t).a - a1).abs());
        }
        println!(
            "{dir:?}: held sheave vs single chain {:e} of the peak a_vib",
            diff / pk
        );
        assert!(diff / pk < SAME_CHAIN_TOL, "{dir:?}: {:e}", diff / pk);
    }
    let h = 0.002;
    let ts: Vec<f64> = (0..=(28.0 / h) as usize).map(|k| k as f64 * h).collect();
    let dir = TravelDirection::Up;
    let held = run_two(&two, &profile, dir, dl, &ts, 1);
    let mut stiff = two.clone();
    stiff.sheave = stiff.speed_loop(113.0, 100.0, 0.7);
    let fast = run_two(&stiff, &profile, dir, dl, &ts, 1);
    let (pe, he) = (
        (peak(&fast.a_vib) / peak(&held.a_vib) - 1.0).abs(),
        rel_history(&fast.a_vib, &held.a_vib),
    );
    let re = (fast.max_traction_ratio() / held.max_traction_ratio() - 1.0).abs();
    println!(
        "100 Hz loop vs held sheave: peak {pe:e}, history {he:e}, traction ratio {re:e}, peak w {:e} m",
        peak(&fast.w)
    );
    assert!(
        pe < 7e-4 && he < 6.5e-3 && re < 1.6e-6,
        "peak {pe:e}, history {he:e}, traction ratio {re:e}"
    );
}

/// `max |a − b| / max |b|` over two equally sampled series.
fn rel_history(a: &[f64], b: &[f64]) -> f64 {
    assert_eq!(a.len(), b.len());
    let d = a
        .iter()
        .zip(b)
        .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()));
    d / peak(b)
}

// -------------------------------------------------------------------------------------------------
// The two-chain reference against the Galerkin coupled simulator (docs/model.md §8)
// -------------------------------------------------------------------------------------------------

/// The coupled drive of a comparison trip (the `[machine]` keys).
#[derive(Debug, Clone)]
struct MachineSpec {
    /// Sheave + rotor inertia \[kg m²\], speed-loop bandwidth \[Hz\] and damping [-].
    inertia: f64,
    speed_loop: f64,
    damping: f64,
    /// Runout \[m\] and its phase \[deg\].
    ecc: f64,
    ecc_phase_deg: f64,
    /// Rated torque \[N m\] and ripple harmonics `(order, fraction of rated torque, phase [deg])`.
    rated_torque: f64,
    ripple: Vec<(f64, f64, f64)>,
}

/// One comparison trip, written once and turned both into problem-file text for the simulator and into
/// the per-rope parameters of the two-chain model.
#[derive(Debug, Clone)]
struct Trip {
    name: &'static str,
    /// Travel \[m\], speed [m/s], acceleration [m/s²], jerk [m/s³].
    travel: f64,
    speed: f64,
    accel: f64,
    jerk: f64,
    /// Top spans of the car and the counterweight sides \[m\].
    top_span: f64,
    cwt_top_span: f64,
    /// Rope count, frame mass \[kg\], load fraction [-], balance ratio [-].
    ropes: u32,
    frame: f64,
    load: f64,
    balance: f64,
    dir: TravelDirection,
    /// Rope loss time \[s\], car damper (whole car) [N s/m].
    eta: f64,
    car_damper: f64,
    machine: Option<MachineSpec>,
    /// Observed relative errors (peak a_vib, a_vib history, max traction ratio) [-]: tolerances 3x.
    seen: (f64, f64, f64),
}

/// Fixed parts of every comparison problem (seed-like car, rope, limits).
const CABIN_KG: f64 = 800.0;
const RATED_KG: f64 = 1000.0;
const PIT_LOOP_M: f64 = 2.0;
/// Total pull of the pit tension device \[N\] (each branch carries half).
const DEVICE_PULL_N: f64 = 4000.0;
const SHEAVE_DIAMETER_M: f64 = 0.64;

impl Trip {
    fn toml(&self) -> String {
        let dir = self.dir.as_str();
        let mut t = format!(
            r#"title = "{name}"
[hoistway]
travel = {travel:?}
top_span = {top:?}
pit_loop = {pit:?}
[car]
cabin_mass = {cabin:?}
rated_load = {rated:?}
[drive]
speed = {speed:?}
acceleration = {accel:?}
sheave_diameter = {sd:?}
groove = "u-undercut"
groove_angle = 95.0
wrap_angle = 180.0
seat_angle = 30.0
[compensation]
mass_ratio = 1.0
tension = {pull:?}
[damping]
rope_loss_time = {eta:?}
car = {cd:?}
[[rope]]
id = "ref-13"
diameter = 0.013
linear_density = 0.58
breaking_load = 75.4e3
axial_stiffness = 6.0e6
[design]
frame_mass = [300.0, 1500.0]
rope_count = [4, 8]
ropes = ["ref-13"]
jerk = [0.3, 1.5]
jerk_mode = "uniform"
[baseline]
frame_mass = {frame:?}
rope_count = {n}
rope = "ref-13"
jerk = {jerk:?}
[cases]
load_fractions = [{load:?}]
directions = ["{dir}"]
[limits]
vibration_pp = 0.30
vibration_a95 = 0.20
acceleration = 1.5
flight_time = 120.0
safety_factor = "en81"
[objective]
minimize = "vibration"
[model]
modes = 8
time_step = 0.002
tail = 2.0
[solver]
seed = 1
[counterweight]
balance = {q:?}
top_span = {wtop:?}
"#,
            name = self.name,
            travel = self.travel,
            top = self.top_span,
            pit = PIT_LOOP_M,
            cabin = CABIN_KG,
            rated = RATED_KG,
            speed = self.speed,
            accel = self.accel,
            sd = SHEAVE_DIAMETER_M,
            pull = DEVICE_PULL_N,
            eta = self.eta,
            cd = self.car_damper,
            frame = self.frame,
            n = self.ropes,
            jerk = self.jerk,
            load = self.load,
            q = self.balance,
            wtop = self.cwt_top_span,
        );
        if let Some(m) = &self.machine {
            t += &format!(
                "[machine]\ninertia = {:?}\nspeed_loop = {:?}\nspeed_loop_damping = {:?}\n\
                 eccentricity = {:?}\neccentricity_phase = {:?}\nrated_torque = {:?}\n",
                m.inertia, m.speed_loop, m.damping, m.ecc, m.ecc_phase_deg, m.rated_torque
            );
            for (order, amp, phase) in &m.ripple {
                t += &format!(
                    "[[machine.ripple]]\norder = {order:?}\namplitude = {amp:?}\nphase = {phase:?}\n"
                );
            }
        }
        t
    }

    /// The same trip as per-rope parameters of the two-chain model (docs/model.md §1, §8.1, §8.3).
    fn two_system(&self) -> TwoSystem {
        let n = self.ropes as f64;
        let (rho, h) = (0.58, self.travel);
        let r = SHEAVE_DIAMETER_M / 2.0;
        let mut sys = TwoSystem {
            rho,
            ea: 6e6,
            eta: self.eta,
            rho_c: rho,
            g: G,
            travel: h,
            l_top: self.top_span,
            l_wtop: self.cwt_top_span,
            car: SpanEnd {
                m: (CABIN_KG + self.frame + self.load * RATED_KG) / n,
                l_ref: PIT_LOOP_M + self.top_span + h,
                f: DEVICE_PULL_N / (2.0 * n),
                c: self.car_damper / n,
            },
            cwt: SpanEnd {
                m: (CABIN_KG + self.frame + self.balance * RATED_KG) / n,
                l_ref: PIT_LOOP_M + self.cwt_top_span + h,
                f: DEVICE_PULL_N / (2.0 * n),
                c: 0.0,
            },
            m_s: 0.0,
            sheave: Sheave::Locked,
            radius: r,
            ecc: 0.0,
            ecc_phase: 0.0,
            ripple: vec![],
        };
        if let Some(m) = &self.machine {
            sys.m_s = m.inertia / (n * r * r);
            sys.ecc = m.ecc;
            sys.ecc_phase = m.ecc_phase_deg.to_radians();
            sys.ripple = m
                .ripple
                .iter()
                .map(|&(order, amp, phase)| Harmonic {
                    order,
                    amp: amp * m.rated_torque / (r * n),
                    phase: phase.to_radians(),
                })
                .collect();
            let l0 = match self.dir {
                TravelDirection::Up => self.top_span + h,
                TravelDirection::Down => self.top_span,
            };
            sys.sheave = sys.speed_loop(l0, m.speed_loop, m.damping);
        }
        sys
    }

    fn profile(&self) -> Profile {
        Profile::new(
            self.travel,
            self.speed,
            self.accel,
            Jerks::uniform(self.jerk),
        )
        .unwrap()
    }
}

/// Agreement of the simulator with the two-chain reference on one trip [-].
#[derive(Debug, Clone, Copy)]
struct CoupledComparison {
    peak_sim: f64,
    peak_lumped: f64,
    peak_err: f64,
    hist_err: f64,
    ratio_sim: f64,
    ratio_lumped: f64,
    ratio_err: f64,
}

/// Run a trip through the public simulator (`Problem::from_toml_str`, `simulate` with the file's
/// settings) and the two-chain reference (element length `dl` \[m\], RK4 step refined by `refine`)
/// on the simulator's own sample times.
fn compare_trip(trip: &Trip, dl: f64, refine: usize) -> CoupledComparison {
    let text = trip.toml();
    let p = Problem::from_toml_str(&text).unwrap_or_else(|e| panic!("{}: {e}\n{text}", trip.name));
    let design = p.baseline.clone().unwrap();
    let r = simulate(&p, &design, &p.cases[0], &p.model).unwrap();
    let s = &r.series;
    let lum = run_two(
        &trip.two_system(),
        &trip.profile(),
        trip.dir,
        dl,
        &s.t,
        refine,
    );
    let (ps, pl) = (peak(&s.car_accel_vib), peak(&lum.a_vib));
    let ratio_sim = r.summary.max_traction_ratio.unwrap();
    let ratio_lumped = lum.max_traction_ratio();
    CoupledComparison {
        peak_sim: ps,
        peak_lumped: pl,
        peak_err: (ps / pl - 1.0).abs(),
        hist_err: rel_history(&s.car_accel_vib, &lum.a_vib),
        ratio_sim,
        ratio_lumped,
        ratio_err: (ratio_sim / ratio_lumped - 1.0).abs(),
    }
}

/// Required agreement with the two-chain reference, at most: peak a_vib, a_vib history (max
/// difference over the trip relative to the peak), maximum traction ratio [-].
const COUPLED_AGREEMENT: (f64, f64, f64) = (0.01, 0.02, 0.002);

/// Element length of the two-chain reference on the comparison trips \[m\] (all have a rope loss time
/// of 3 ms, like [`lumped_dl`]).
const COUPLED_DL_M: f64 = 4.0;

fn seed_trip(name: &'static str, dir: TravelDirection, load: f64) -> Trip {
    Trip {
        name,
        travel: 108.0,
        speed: 6.0,
        accel: 1.0,
        jerk: 0.5,
        top_span: 5.0,
        cwt_top_span: 4.0,
        ropes: 6,
        frame: 540.0,
        load,
        balance: 0.45,
        dir,
        eta: 0.003,
        car_damper: 0.0,
        machine: None,
        seen: (0.0, 0.0, 0.0),
    }
}

fn machine(f_b: f64, ecc: f64, ecc_phase_deg: f64, ripple: Vec<(f64, f64, f64)>) -> MachineSpec {
    MachineSpec {
        inertia: 60.0,
        speed_loop: f_b,
        damping: 0.7,
        ecc,
        ecc_phase_deg,
        rated_torque: 6000.0,
        ripple,
    }
}

/// The comparison trips: up and down, loaded and empty, sheave held (counterweight only) and speed
/// loops of 0.5–10 Hz, with and without runout and ripple, travel 20–500 m. `seen`: the figures
/// observed against the simulator (peak a_vib, a_vib history, max traction ratio, relative), with the
/// span-adaptive step `simulate` takes (on the seed trips it lengthens the step on the long spans from
/// 1.2 ms to 2 ms: the history figures grew from 0.5–1.4e-3 to 0.6–5.3e-3, all far inside the
/// requirement [`COUPLED_AGREEMENT`]); the
/// reference's own discretisation error is of the same order (halving its element length changes
/// them by up to 4.1e-4, 2.5e-3 and 5.5e-6, [`two_chain_reference_is_converged`]).
fn coupled_trips() -> Vec<Trip> {
    use TravelDirection::{Down, Up};
    vec![
        Trip {
            seen: (1.80e-5, 8.21e-4, 6.30e-7),
            ..seed_trip("seed up, rated load, counterweight, rigid sheave", Up, 1.0)
        },
        Trip {
            machine: Some(machine(3.0, 5e-5, 0.0, vec![])),
            seen: (2.12e-4, 5.79e-4, 6.37e-7),
            ..seed_trip("seed up, rated load, 3 Hz loop, 0.05 mm runout", Up, 1.0)
        },
        Trip {
            machine: Some(machine(1.5, 0.0, 0.0, vec![(6.0, 0.01, 0.0)])),
            car_damper: 2000.0,
            seen: (2.64e-4, 5.33e-3, 1.49e-6),
            ..seed_trip(
                "seed down, empty, 1.5 Hz loop, 1 % 6th-order ripple, car damper",
                Down,
                0.0,
            )
        },
        Trip {
            machine: Some(machine(5.0, 2e-5, 0.0, vec![(6.0, 0.01, 0.0)])),
            seen: (3.09e-5, 2.48e-3, 2.80e-6),
            ..seed_trip(
                "seed down, half load, 5 Hz loop, runout and ripple",
                Down,
                0.5,
            )
        },
        Trip {
            travel: 20.0,
            speed: 2.5,
            accel: 0.8,
            jerk: 0.8,
            top_span: 4.0,
            cwt_top_span: 3.0,
            machine: Some(machine(
                10.0,
                3e-5,
                90.0,
                vec![(6.0, 0.02, 30.0), (12.0, 0.01, 0.0)],
            )),
            seen: (1.60e-4, 1.59e-3, 7.03e-6),
            ..seed_trip(
                "20 m up, empty, 10 Hz loop, runout and two ripple orders",
                Up,
                0.0,
            )
        },
        Trip {
            travel: 500.0,
            speed: 10.0,
            accel: 1.2,
            jerk: 1.0,
            machine: Some(machine(0.5, 3e-5, 45.0, vec![])),
            seen: (9.29e-5, 8.03e-4, 1.01e-5),
            ..seed_trip(
                "500 m down, rated load, 10 m/s, 0.5 Hz loop, runout",
                Down,
                1.0,
            )
        },
    ]
}

/// Compare every trip and assert each one's tolerances (3x its observed figures, at most
/// [`COUPLED_AGREEMENT`]).
fn assert_coupled_agree(trips: &[Trip]) {
    let mut report = String::new();
    let mut ok = true;
    for trip in trips {
        let c = compare_trip(trip, COUPLED_DL_M, 1);
        let t = |seen: f64, cap: f64| (3.0 * seen).min(cap);
        let tol = (
            t(trip.seen.0, COUPLED_AGREEMENT.0),
            t(trip.seen.1, COUPLED_AGREEMENT.1),
            t(trip.seen.2, COUPLED_AGREEMENT.2),
        );
        report += &format!(
            "{}: peak a_vib sim {:.5} lumped {:.5} ({:.2e}, tol {:.1e}); history {:.2e} (tol {:.1e}); \
             max traction ratio sim {:.6} lumped {:.6} ({:.2e}, tol {:.1e})\n",
            trip.name,
            c.peak_sim,
            c.peak_lumped,
            c.peak_err,
            tol.0,
            c.hist_err,
            tol.1,
            c.ratio_sim,
            c.ratio_lumped,
            c.ratio_err,
            tol.2
        );
        ok &= c.peak_err < tol.0 && c.hist_err < tol.1 && c.ratio_err < tol.2;
    }
    println!("{report}");
    assert!(ok, "coupled simulator vs two-chain reference:\n{report}");
}

/// docs/model.md §8 against the independent two-chain reference, through the public API (problem
/// text with `[counterweight]` and `[machine]`, `simulate`): the seed trips (held sheave, 3 Hz loop
/// with runout, 1.5 Hz loop with ripple and car damper, 5 Hz loop with both).
#[test]
fn coupled_simulator_agrees_with_two_chain_reference_on_seed_trips() {
    assert_coupled_agree(&coupled_trips()[..4]);
}

/// The same on the ends of the travel range: 20 m with a 10 Hz loop, 500 m at 10 m/s with a 0.5 Hz
/// loop.
#[test]
fn coupled_simulator_agrees_with_two_chain_reference_on_20m_and_500m() {
    assert_coupled_agree(&coupled_trips()[4..]);
}

/// The two-chain reference is converged at [`COUPLED_DL_M`] on every comparison trip: halving the
/// element length changes the peak a_vib, the a_vib history and the maximum traction ratio by less than
/// a third of the agreement required of the simulator (slow: about 2 min in release).
#[test]
#[ignore = "slow convergence check (~2 min in release)"]
fn two_chain_reference_is_converged() {
    let mut report = String::new();
    let mut ok = true;
    for trip in coupled_trips() {
        let (sys, profile) = (trip.two_system(), trip.profile());
        let h = 0.002;
        let ts: Vec<f64> = (0..=((profile.flight_time() + 2.0) / h).ceil() as usize)
            .map(|k| k as f64 * h)
            .collect();
        let coarse = run_two(&sys, &profile, trip.dir, COUPLED_DL_M, &ts, 1);
        let fine = run_two(&sys, &profile, trip.dir, COUPLED_DL_M / 2.0, &ts, 1);
        let pe = (peak(&coarse.a_vib) / peak(&fine.a_vib) - 1.0).abs();
        let he = rel_history(&coarse.a_vib, &fine.a_vib);
        let re = (coarse.max_traction_ratio() / fine.max_traction_ratio() - 1.0).abs();
        report += &format!(
            "{}: Δ/2 changes peak {pe:.2e}, history {he:.2e}, traction ratio {re:.2e}\n",
            trip.name
        );
        ok &= pe < COUPLED_AGREEMENT.0 / 3.0
            && he < COUPLED_AGREEMENT.1 / 3.0
            && re < COUPLED_AGREEMENT.2 / 3.0;
    }
    println!("{report}");
    assert!(ok, "two-chain reference not converged:\n{report}");
}

// -------------------------------------------------------------------------------------------------
// The emergency stop on the two-chain reference (docs/model.md §11) against `sim::stop`
// -------------------------------------------------------------------------------------------------
//
// The trip runs on the speed loop up to the command. There the split of the span into a commanded
// part and the rim's `w` is changed: the commanded span is frozen at its value at the command
// (`v = a = 0`) and the rim takes over its speed (`ẇ += v`), which leaves every material quantity
// (`l + w`, `V = v + ẇ`) unchanged, so from then on `w` is the rim's whole motion. The end masses
// follow the actual span `l ± w` (the compensation below them changes by metres during a stop). The
// drive is off: the rim is free for the brake delay, then the brake's Coulomb force `F_b` acts
// against `ẇ`; a step in which `ẇ` changes sign ends with the rim held (`ẇ = 0`, `ẅ = 0`), and the
// rim is released with `F_b` in the holding sense when the force that holding needs exceeds `F_b`.
// RK4 as for the trips; the rim's speed is continuous, so only the held/sliding switch is a
// discontinuity, resolved to one step (about 0.15 ms).

/// Figures of one emergency stop, from the command to the end of the run (all ropes).
#[derive(Debug, Clone, Copy)]
struct StopFigures {
    /// Largest car retardation (acceleration against the direction of travel) [m/s²].
    peak_retardation: f64,
    /// Smallest rope force on the sheave, car and counterweight side \[N\].
    min_car: f64,
    min_cwt: f64,
    /// Largest sheave-tension ratio [-].
    max_ratio: f64,
    /// Rim travel from the command to the hold \[m\].
    rim_travel: f64,
    /// Time from the command to the hold \[s\].
    t_hold: f64,
}

/// One emergency stop on the two-chain model: the trip of `profile` in `dir` on the speed loop, the
/// command at `t_command` \[s\], brake force per rope at the rim `f_b` \[N\] after the delay `t_d`
/// \[s\] (rising linearly from 0 over `t_r` \[s\], at once for 0; each step takes the force at its
/// midpoint), followed for `hold_time` \[s\] after the hold; element length `dl` \[m\], `ropes` to turn per-rope
/// tensions into sheave forces.
#[allow(clippy::too_many_arguments)]
fn run_two_stop(
    sys: &TwoSystem,
    profile: &Profile,
    dir: TravelDirection,
    dl: f64,
    t_command: f64,
    f_b: f64,
    t_d: f64,
    t_r: f64,
    hold_time: f64,
    ropes: f64,
) -> StopFigures {
    let kin = |t: f64| sys.kin(profile, dir, t);
    let mut c = TwoChain::new_static(sys, dl, &kin(0.0));
    c.actual_span = true;
    let h_max = c.max_step();
    let n_cmd = (t_command / h_max).ceil() as usize;
    let h = t_command / n_cmd as f64;
    for k in 0..n_cmd {
        c.step(k as f64 * h, h, &kin);
    }
    let kc = kin(t_command);
    let s_c = profile.state(t_command).s;
    let frozen = sys.kin_at(
        Span {
            l: kc.car.l,
            v: 0.0,
            a: 0.0,
        },
        s_c,
        0.0,
        0.0,
    );
    // The rim is the last coordinate (remeshing moves its index).
    *c.xd.last_mut().unwrap() += kc.car.v;
    let kf = |_t: f64| frozen;
    let w_c = c.w();
    // Car moving up (z) on an up trip: the retardation is −a_car (z up) = ÿ_0 (x down).
    let u = match dir {
        TravelDirection::Up => 1.0,
        TravelDirection::Down => -1.0,
    };
    let h2 = if t_d > 0.0 {
        t_d / (t_d / h_max).ceil()
    } else {
        h_max
    };
    let mut fig = StopFigures {
        peak_retardation: f64::NEG_INFINITY,
        min_car: f64::INFINITY,
        min_cwt: f64::INFINITY,
        max_ratio: 0.0,
        rim_travel: f64::NAN,
        t_hold: f64::NAN,
    };
    let mut held = false;
    let mut t_hold: Option<f64> = None;
    let mut k = 0usize;
    loop {
        let t0 = t_command + k as f64 * h2;
        k += 1;
        let braking = t0 >= t_command + t_d - 1e-9;
        let f_b = if t_r > 0.0 {
            f_b * ((t0 + 0.5 * h2 - t_command - t_d) / t_r).clamp(0.0, 1.0)
        } else {
            f_b
        };
        let wd0 = *c.xd.last().unwrap();
        c.rim = Some(if !braking {
            RimForce::Force(0.0)
        } else if held {
            c.rim = Some(RimForce::Held);
            let hold = c.outputs(&frozen).hold;
            if hold.abs() > f_b {
                held = false;
                RimForce::Force(f_b * hold.signum())
            } else {
                RimForce::Held
            }
        } else {
            RimForce::Force(-f_b * wd0.signum())
        });
        let sliding_from = if braking && !held { Some(wd0) } else { None };
        c.step(t0, h2, &kf);
        let t1 = t0 + h2;
        if let Some(wd0) = sliding_from {
            let wd1 = *c.xd.last().unwrap();
            if wd0 != 0.0 && wd1 * wd0 <= 0.0 {
                held = true;
                let frac = wd0 / (wd0 - wd1);
                if t_hold.is_none() {
                    t_hold = Some(t0 + frac * h2);
                    fig.rim_travel = (c.w() - w_c).abs();
                }
                *c.xd.last_mut().unwrap() = 0.0;
                c.rim = Some(RimForce::Held);
            }
        }
        let o = c.outputs(&frozen);
        let (tc, tw) = (ropes * o.n_car, ropes * o.n_cwt);
        fig.peak_retardation = fig.peak_retardation.max(u * o.car_acc);
        fig.min_car = fig.min_car.min(tc);
        fig.min_cwt = fig.min_cwt.min(tw);
        fig.max_ratio = fig.max_ratio.max(tc.max(tw) / tc.min(tw));
        match t_hold {
            Some(th) if t1 >= th + hold_time => break,
            _ => {}
        }
        assert!(t1 < t_command + 20.0, "two-chain stop not held in 20 s");
    }
    fig.t_hold = t_hold.unwrap() - t_command;
    fig
}

/// docs/model.md §11 against the independent two-chain reference: four seed-like emergency stops
/// (108 m, 6 m/s, 6 ropes, 3 Hz loop, rope loss time 3 ms, no car damper, no runout or ripple; up
/// and down, empty and 125 % load, at the lowest and the highest position of the cruise), brake
/// 5000 N m after 0.2 s (it holds the 125 % load: 2.6 kN per rope at the rim against 1.3 kN of
/// out-of-balance; no span goes slack). The traction limit given to the simulator is out of reach (100), so both
/// models run the stop to the hold whatever the groove would say: the ratio itself is compared.
/// The same four stops again with the brake torque rising linearly over [`STOP_RISE_S`].
/// The simulator with the settings a stop gets (8 modes, 1 ms step). Required by the stop's
/// specification: peak car retardation within 2 %, minimum sheave forces within 2 % of the static
/// force, largest traction ratio within 1 %, rim travel within 2 %.
/// Brake torque rise of the ramped stops of the comparison \[s\] (a gearless disc brake's, the
/// default of `emergency_stop.brake_rise`).
const STOP_RISE_S: f64 = 0.05;

#[test]
fn emergency_stop_agrees_with_two_chain_reference() {
    use hoistopt::sim::stop::{cruise_positions, passing_time, simulate_stop, StopEnd, StopInput};
    use hoistopt::sim::{DriveModel, Model, PiDrive};
    use TravelDirection::{Down, Up};
    let profile = seed_profile();
    let ropes = 6.0;
    let (t_b, t_d) = (5000.0, 0.2);
    let mut report = String::new();
    let mut worst = [0.0f64; 4];
    // (direction, load fraction, cruise end: 0 lowest, 1 highest position).
    let mut worst_ramp = [0.0f64; 4];
    for (dir, load, end, t_r) in [
        (Up, 0.0, 1, 0.0),
        (Up, 1.25, 0, 0.0),
        (Down, 0.0, 0, 0.0),
        (Down, 1.25, 1, 0.0),
        (Up, 0.0, 1, STOP_RISE_S),
        (Up, 1.25, 0, STOP_RISE_S),
        (Down, 0.0, 0, STOP_RISE_S),
        (Down, 1.25, 1, STOP_RISE_S),
    ] {
        let mut two = seed_two(0.003, None, 0.0, vec![]);
        two.car.m = (800.0 + 540.0 + load * 1000.0) / ropes;
        let l0 = match dir {
            Up => two.l_top + two.travel,
            Down => two.l_top,
        };
        two.sheave = two.speed_loop(l0, 3.0, 0.7);
        let Sheave::Loop { k_p, k_i } = two.sheave else {
            unreachable!()
        };
        let car = RopeSystem {
            m: two.car.m,
            rho: two.rho,
            ea: two.ea,
            eta: two.eta,
            rho_c: two.rho_c,
            travel: two.travel,
            l_top: two.l_top,
            l_pit: 2.0,
            f: two.car.f,
            c_car: 0.0,
        };
        let model = Model {
            cwt: Some(car.counterweight_side(two.cwt.m, two.l_wtop)),
            car,
            drive: DriveModel::SpeedLoop(PiDrive {
                m_s: two.m_s,
                k_p,
                k_i,
                radius: two.radius,
                eccentricity: 0.0,
                eccentricity_phase: 0.0,
                ripple: vec![],
            }),
        };
        let z = cruise_positions(&profile, dir).unwrap()[end];
        let t_c = passing_time(&profile, dir, z).unwrap();
        let limit = |_v: f64| 100.0;
        let run = simulate_stop(&StopInput {
            model: &model,
            profile: &profile,
            direction: dir,
            ropes,
            brake_torque: t_b,
            brake_delay: t_d,
            brake_rise: t_r,
            t_command: t_c,
            modes: 8,
            time_step: 1e-3,
            rho_inf: 0.9,
            hold_time: 1.0,
            max_duration: 10.0,
            traction_limit: &limit,
        })
        .unwrap();
        assert_eq!(run.end, StopEnd::Held, "{dir:?} {load}: {:?}", run.end);
        let s = &run.series;
        let u = match dir {
            Up => 1.0,
            Down => -1.0,
        };
        let r = run.command_index..s.t.len();
        let sim = StopFigures {
            peak_retardation: r
                .clone()
                .map(|k| -u * s.car_accel[k])
                .fold(f64::MIN, f64::max),
            min_car: r.clone().map(|k| s.tension_car[k]).fold(f64::MAX, f64::min),
            min_cwt: r.clone().map(|k| s.tension_cwt[k]).fold(f64::MAX, f64::min),
            max_ratio: r.clone().map(|k| s.ratio[k]).fold(0.0, f64::max),
            rim_travel: run.rim_travel,
            t_hold: run.t_hold.unwrap() - run.t_command,
        };
        let lum = run_two_stop(
            &two,
            &profile,
            dir,
            COUPLED_DL_M,
            run.t_command,
            t_b / (ropes * two.radius),
            t_d,
            t_r,
            1.0,
            ropes,
        );
        // Static sheave forces at the command's spans, all ropes (docs/model.md §8.7.3).
        let kc = two.kin(&profile, dir, run.t_command);
        let t_static_car = ropes * (two.m_star(&two.car, kc.car.l) * G + two.car.f);
        let t_static_cwt = ropes * (two.m_star(&two.cwt, kc.cwt.l) * G + two.cwt.f);
        let errs = [
            (sim.peak_retardation / lum.peak_retardation - 1.0).abs(),
            ((sim.min_car - lum.min_car) / t_static_car)
                .abs()
                .max(((sim.min_cwt - lum.min_cwt) / t_static_cwt).abs()),
            (sim.max_ratio / lum.max_ratio - 1.0).abs(),
            (sim.rim_travel / lum.rim_travel - 1.0).abs(),
        ];
        let w_set = if t_r > 0.0 {
            &mut worst_ramp
        } else {
            &mut worst
        };
        for (w, e) in w_set.iter_mut().zip(errs) {
            *w = w.max(e);
        }
        report += &format!(
            "{dir:?} {load} z {z:.1} rise {t_r}: retardation {:.4} / {:.4} m/s² ({:.2e}); min car {:.0} / {:.0} N, \
             min cwt {:.0} / {:.0} N ({:.2e} of static); ratio {:.5} / {:.5} ({:.2e}); rim travel {:.4} / {:.4} m \
             ({:.2e}); hold after {:.4} / {:.4} s\n",
            sim.peak_retardation,
            lum.peak_retardation,
            errs[0],
            sim.min_car,
            lum.min_car,
            sim.min_cwt,
            lum.min_cwt,
            errs[1],
            sim.max_ratio,
            lum.max_ratio,
            errs[2],
            sim.rim_travel,
            lum.rim_travel,
            errs[3],
            sim.t_hold,
            lum.t_hold,
        );
    }
    println!("{report}worst: {worst:?}, with the rise: {worst_ramp:?}");
    // Observed (worst of the four stops): peak retardation 9.3e-5, minimum sheave force 4.6e-4 of
    // the static force, largest ratio 4.4e-4, rim travel 6.0e-4 (the simulator's rim stops about
    // 3 mm later: its hold is the end of the 1 ms step in which the speed crosses zero); the
    // tolerances are 3x these, inside the specification's 2 %, 2 %, 1 %, 2 %. (Before the held
    // rim's rates were set to exactly zero, a brake release read the held rim's 1e-18 m/s of
    // rounding as a sign change and re-held at once with inconsistent accelerations: a one-sample
    // dip of the counterweight force, 1.7 % of the static force at a 1 ms step, halving with the
    // step; this comparison found it.)
    const STOP_TOL: [f64; 4] = [2.8e-4, 1.4e-3, 1.3e-3, 1.8e-3];
    for (i, (w, tol)) in worst.iter().zip(STOP_TOL).enumerate() {
        assert!(w < &tol, "figure {i}: {w:e} against {tol:e}\n{report}");
    }
    // With the torque rising over STOP_RISE_S (docs/model.md §11.2; the two-chain model takes each
    // step's force at its midpoint, the simulator at the end of its 1 ms step), the same four stops.
    // Observed: peak retardation 4.6e-3 (down 1.25: 3.734 against 3.716 m/s²), minimum sheave force
    // 1.2e-3 of the static force, largest ratio 2.1e-3, rim travel 2.1e-4. Tolerances 3x these,
    // inside the specification's 2 %, 2 %, 1 %, 2 %.
    const STOP_RAMP_TOL: [f64; 4] = [1.4e-2, 3.5e-3, 6.2e-3, 6.3e-4];
    for (i, (w, tol)) in worst_ramp.iter().zip(STOP_RAMP_TOL).enumerate() {
        assert!(
            w < &tol,
            "figure {i} (rise): {w:e} against {tol:e}\n{report}"
        );
    }
}
