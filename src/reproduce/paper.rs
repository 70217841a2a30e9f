//! The paper's published numbers (sec:Numerical-Examples), copied from its LaTeX source and
//! used only as reference values printed beside ours. They come from the paper's topology and
//! initial states (fig:network_topology), which we do not have.

/// ρ of Table 1's rows.
pub const TABLE1_RHO: [f64; 3] = [0.2, 0.5, 0.8];

/// σ of Table 1's column groups.
pub const TABLE1_SIGMA: [f64; 3] = [1e1, 1e3, 1e5];

/// The paper's Table 1 (TableForMcandSc): `TABLE1[row ρ][column σ] = (m_C, s_C)`.
pub const TABLE1: [[(f64, f64); 3]; 3] = [
    [(1.143, 0.005), (1.108, 0.015), (1.110, 0.013)],
    [(1.822, 0.006), (1.663, 0.029), (1.682, 0.035)],
    [(4.532, 0.035), (3.962, 0.086), (4.010, 0.107)],
];

/// Runs per cell of the paper's Table 1.
pub const TABLE1_RUNS: u64 = 50;

/// fig:agent-states-deterministic-attack, top: attack on/off switches in [0, 5] and t_C.
pub const FIG5_LOW: (u64, f64) = (7, 3.85);

/// fig:agent-states-deterministic-attack, bottom: switches in [0, 5] and t_C.
pub const FIG5_HIGH: (u64, f64) = (7935, 3.91);

/// fig:agent-states-wiser-attack: every attempt in [0, 3.18] is blocked.
pub const FIG6_FIRST_SUCCESS: f64 = 3.18;

/// fig:agent-states-wiser-attack: t_C (also the Tⁱ = Δⁱ/1.01 value of the last Remark).
pub const FIG6_T_C: f64 = 12.79;

/// The last Remark: t_C with Tⁱ = Δⁱ/2.1.
pub const HOLD_2_1_T_C: f64 = 22.92;
