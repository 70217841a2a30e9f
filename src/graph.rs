//! The communication topology 𝒢 = (𝒱, ℰ): undirected, connected, agents numbered 1..n as in
//! the paper (stored 0-based), in compressed adjacency form so that Nᵢ is a slice.
//!
//! ```text
//! aveⁱ(x) = Σ_{j∈Nᵢ} (xʲ − xⁱ)        V(x) = ½ xᵀLx = ½ Σ_{{i,j}∈ℰ} (xⁱ − xʲ)²
//! ```
//! (sec:Multi-Agent-Consensus-Problem.)
use rand_chacha::rand_core::{RngCore, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::fmt;

/// Why a list of edges is not an undirected connected graph on 1..n.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum GraphError {
    /// No edges at all (a consensus problem needs n ≥ 2 agents).
    Empty,
    /// An agent numbered 0 (agents are 1..n).
    ZeroIndex {
        /// Position of the edge in the list, 1-based.
        edge: usize,
    },
    /// An edge {i, i}.
    SelfLoop {
        /// The agent, 1-based.
        agent: usize,
    },
    /// The same edge listed twice (in either orientation).
    Duplicate {
        /// One end, 1-based.
        a: usize,
        /// The other end, 1-based.
        b: usize,
    },
    /// An agent in 1..n appears in no edge.
    Missing {
        /// The agent, 1-based.
        agent: usize,
    },
    /// An agent number above [`MAX_AGENTS`].
    TooMany {
        /// The agent, 1-based.
        agent: usize,
    },
    /// The graph has several connected components.
    Disconnected {
        /// An agent not reachable from agent 1, 1-based.
        agent: usize,
    },
}

impl fmt::Display for GraphError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Empty => write!(f, "the graph has no edges (at least 2 agents are needed)"),
            Self::ZeroIndex { edge } => {
                write!(f, "edge {edge} names agent 0; agents are numbered 1..n")
            }
            Self::SelfLoop { agent } => write!(f, "self-loop at agent {agent}"),
            Self::Duplicate { a, b } => write!(f, "edge [{a}, {b}] is listed twice"),
            Self::Missing { agent } => write!(
                f,
                "agent {agent} appears in no edge (agents must be exactly 1..n)"
            ),
            Self::TooMany { agent } => write!(
                f,
                "an edge names agent {agent}; at most {MAX_AGENTS} agents are supported"
            ),
            Self::Disconnected { agent } => write!(
                f,
                "the graph is not connected: agent {agent} cannot be reached from agent 1 \
                 (sec:Multi-Agent-Consensus-Problem requires a connected graph)"
            ),
        }
    }
}

impl std::error::Error for GraphError {}

/// Largest number of agents n of a graph read from edges.
pub const MAX_AGENTS: usize = 1_000_000;

/// An undirected connected graph on agents 0..n (1..n in the paper's numbering).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Graph {
    offsets: Vec<usize>,
    targets: Vec<u32>,
    edges: Vec<(u32, u32)>,
}

impl Graph {
    /// Build from 1-based edges `[i, j]`; n is the largest index.
    ///
    /// # Errors
    /// [`GraphError`] for agent 0, self-loops, duplicates, gaps in 1..n and disconnected graphs.
    pub fn from_edges(edges: &[(usize, usize)]) -> Result<Self, GraphError> {
        if edges.is_empty() {
            return Err(GraphError::Empty);
        }
        let mut n = 0;
        for (k, &(a, b)) in edges.iter().enumerate() {
            if a == 0 || b == 0 {
                return Err(GraphError::ZeroIndex { edge: k + 1 });
            }
            if a == b {
                return Err(GraphError::SelfLoop { agent: a });
            }
            if a.max(b) > MAX_AGENTS {
                return Err(GraphError::TooMany { agent: a.max(b) });
            }
            n = n.max(a).max(b);
        }
        // k edges touch at most 2k agents: with n larger, an agent is missing. Find the first
        // one from the agents named, without allocating anything of size n.
        if n > 2 * edges.len() {
            let mut named: Vec<usize> = edges.iter().flat_map(|&(a, b)| [a, b]).collect();
            named.sort_unstable();
            named.dedup();
            let agent = named
                .iter()
                .enumerate()
                .find(|(k, &a)| a != k + 1)
                .map_or(named.len() + 1, |(k, _)| k + 1);
            return Err(GraphError::Missing { agent });
        }
        let mut seen = std::collections::HashSet::with_capacity(edges.len());
        let mut zero_based = Vec::with_capacity(edges.len());
        for &(a, b) in edges {
            let key = (a.min(b), a.max(b));
            if !seen.insert(key) {
                return Err(GraphError::Duplicate { a, b });
            }
            zero_based.push(((a - 1) as u32, (b - 1) as u32));
        }
        let g = Self::build(n, zero_based);
        if let Some(agent) = (0..n).find(|&i| g.degree(i) == 0) {
            return Err(GraphError::Missing { agent: agent + 1 });
        }
        // Breadth-first search from agent 1.
        let mut reached = vec![false; n];
        let mut stack = vec![0usize];
        reached[0] = true;
        while let Some(i) = stack.pop() {
            for &j in g.neighbors(i) {
                let j = j as usize;
                if !reached[j] {
                    reached[j] = true;
                    stack.push(j);
                }
            }
        }
        if let Some(agent) = reached.iter().position(|r| !r) {
            return Err(GraphError::Disconnected { agent: agent + 1 });
        }
        Ok(g)
    }

    fn build(n: usize, edges: Vec<(u32, u32)>) -> Self {
        let mut deg = vec![0usize; n];
        for &(a, b) in &edges {
            deg[a as usize] += 1;
            deg[b as usize] += 1;
        }
        let mut offsets = vec![0usize; n + 1];
        for i in 0..n {
            offsets[i + 1] = offsets[i] + deg[i];
        }
        let mut fill = offsets.clone();
        let mut targets = vec![0u32; offsets[n]];
        for &(a, b) in &edges {
            targets[fill[a as usize]] = b;
            fill[a as usize] += 1;
            targets[fill[b as usize]] = a;
            fill[b as usize] += 1;
        }
        for i in 0..n {
            targets[offsets[i]..offsets[i + 1]].sort_unstable();
        }
        Self {
            offsets,
            targets,
            edges,
        }
    }

    /// The ring 1–2–…–n–1 (n ≥ 3).
    ///
    /// # Panics
    /// If n < 3.
    pub fn ring(n: usize) -> Self {
        assert!(n >= 3, "a ring needs at least 3 agents");
        Self::build(
            n,
            (0..n).map(|i| (i as u32, ((i + 1) % n) as u32)).collect(),
        )
    }

    /// The path 1–2–…–n (n ≥ 2).
    ///
    /// # Panics
    /// If n < 2.
    pub fn path(n: usize) -> Self {
        assert!(n >= 2, "a path needs at least 2 agents");
        Self::build(n, (0..n - 1).map(|i| (i as u32, (i + 1) as u32)).collect())
    }

    /// The rows × cols grid (4-neighbour), agents numbered row by row.
    ///
    /// # Panics
    /// If rows · cols < 2.
    pub fn grid(rows: usize, cols: usize) -> Self {
        assert!(rows * cols >= 2, "a grid needs at least 2 agents");
        let mut e = Vec::new();
        for r in 0..rows {
            for c in 0..cols {
                let i = (r * cols + c) as u32;
                if c + 1 < cols {
                    e.push((i, i + 1));
                }
                if r + 1 < rows {
                    e.push((i, i + cols as u32));
                }
            }
        }
        Self::build(rows * cols, e)
    }

    /// A random d-regular simple connected graph on n agents, drawn from `seed` by the
    /// Steger–Wormald pairing (asymptotically uniform for fixed d): the n·d half-edges are
    /// paired one by one, each pair drawn uniformly among the unpaired half-edges and kept only
    /// if it makes neither a loop nor a double edge; a draw that gets stuck, or a graph that is
    /// not connected, is thrown away and drawn again from the same stream, so the same
    /// (n, d, seed) gives the same graph on every machine.
    ///
    /// ```text
    /// stream:  rand_chacha::ChaCha8Rng::seed_from_u64(seed), stream 0 (version pinned)
    /// draw:    j uniform in 0..m by Lemire's multiply-and-reject on next_u64 (unbiased)
    /// edges:   sorted, (i, j) with i < j, so equal graphs have equal edge lists
    /// ```
    ///
    /// # Errors
    /// [`FamilyError`] when n·d is odd, d ≥ n, d = 0, n or n·d is past its limit, or no simple
    /// connected graph was drawn in [`REGULAR_TRIES`] tries (d = 1 with n > 2, d = 2 with large n:
    /// a random 2-regular graph is a union of cycles; use the ring).
    pub fn regular(n: usize, d: usize, seed: u64) -> Result<Self, FamilyError> {
        if !(2..=MAX_AGENTS).contains(&n) {
            return Err(FamilyError::Agents { n });
        }
        if d == 0 || d >= n {
            return Err(FamilyError::Degree { n, d });
        }
        if (n * d) % 2 == 1 {
            return Err(FamilyError::OddStubs { n, d });
        }
        if n * d > MAX_HALF_EDGES {
            return Err(FamilyError::TooManyEdges { n, d });
        }
        if d == 1 && n > 2 {
            return Err(FamilyError::NotConnected { n, d, tries: 0 });
        }
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        for _ in 0..REGULAR_TRIES {
            if let Some(mut edges) = pair_half_edges(n, d, &mut rng) {
                edges.sort_unstable();
                let g = Self::build(n, edges);
                if g.connected() {
                    return Ok(g);
                }
            }
        }
        Err(FamilyError::NotConnected {
            n,
            d,
            tries: REGULAR_TRIES,
        })
    }

    fn connected(&self) -> bool {
        let n = self.n();
        let mut reached = vec![false; n];
        let mut stack = vec![0usize];
        reached[0] = true;
        let mut count = 1;
        while let Some(i) = stack.pop() {
            for &j in self.neighbors(i) {
                let j = j as usize;
                if !reached[j] {
                    reached[j] = true;
                    count += 1;
                    stack.push(j);
                }
            }
        }
        count == n
    }

    /// n, the number of agents.
    pub fn n(&self) -> usize {
        self.offsets.len() - 1
    }

    /// dⁱ, the degree of agent `i` (0-based).
    #[inline]
    pub fn degree(&self, i: usize) -> usize {
        self.offsets[i + 1] - self.offsets[i]
    }

    /// Nᵢ, the neighbours of agent `i` (0-based), sorted.
    #[inline]
    pub fn neighbors(&self, i: usize) -> &[u32] {
        &self.targets[self.offsets[i]..self.offsets[i + 1]]
    }

    /// Request agent i's entry of the row index (a hint: [`crate::prefetch`]).
    #[inline(always)]
    pub(crate) fn prefetch_offsets(&self, i: usize) {
        if let Some(o) = self.offsets.get(i + 1) {
            crate::prefetch::prefetch(o);
        }
    }

    /// Request agent i's row of neighbours (a hint; it reads the row index).
    #[inline(always)]
    pub(crate) fn prefetch_row(&self, i: usize) {
        if let (Some(&a), Some(&b)) = (self.offsets.get(i), self.offsets.get(i + 1)) {
            if let Some(first) = self.targets.get(a) {
                crate::prefetch::prefetch(first);
            }
            if let Some(last) = self.targets.get(b.wrapping_sub(1)) {
                crate::prefetch::prefetch(last);
            }
        }
    }

    /// The edges, 0-based, in input order.
    pub fn edges(&self) -> &[(u32, u32)] {
        &self.edges
    }

    /// The largest degree.
    pub fn max_degree(&self) -> usize {
        (0..self.n()).map(|i| self.degree(i)).max().unwrap_or(0)
    }
}

/// Largest n·d of [`Graph::regular`] (2·10⁷ half-edges: 10⁷ edges, about 0.3 GB while built).
pub const MAX_HALF_EDGES: usize = 20_000_000;

/// How many pairings [`Graph::regular`] draws before it gives up.
pub const REGULAR_TRIES: usize = 100;

/// Why a graph of a named family ([`Graph::ring`], [`Graph::grid`], [`Graph::regular`], or a
/// [`GraphSpec`]) cannot be built.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum FamilyError {
    /// The text is not `ring:N`, `grid:RxC` or `regular:N,D,SEED`.
    Syntax,
    /// Too few agents for the family, or more than [`MAX_AGENTS`].
    Agents {
        /// The number of agents asked for.
        n: usize,
    },
    /// A ring needs n ≥ 3.
    RingTooSmall {
        /// The number of agents asked for.
        n: usize,
    },
    /// d = 0 or d ≥ n: no simple d-regular graph on n agents.
    Degree {
        /// Agents.
        n: usize,
        /// Degree.
        d: usize,
    },
    /// n·d odd: the half-edges cannot be paired.
    OddStubs {
        /// Agents.
        n: usize,
        /// Degree.
        d: usize,
    },
    /// n·d above [`MAX_HALF_EDGES`].
    TooManyEdges {
        /// Agents.
        n: usize,
        /// Degree.
        d: usize,
    },
    /// No simple connected d-regular graph was drawn.
    NotConnected {
        /// Agents.
        n: usize,
        /// Degree.
        d: usize,
        /// Pairings drawn.
        tries: usize,
    },
}

impl fmt::Display for FamilyError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Syntax => write!(
                f,
                "expected ring:N, grid:RxC or regular:N,D,SEED (e.g. ring:1000, grid:100x100, \
                 regular:1000000,10,1)"
            ),
            Self::Agents { n } => write!(
                f,
                "{n} agents: a graph needs between 2 and {MAX_AGENTS} agents"
            ),
            Self::RingTooSmall { n } => {
                write!(f, "a ring needs at least 3 agents, found N = {n}")
            }
            Self::Degree { n, d } => write!(
                f,
                "D = {d} with N = {n}: a simple D-regular graph needs 1 ≤ D < N"
            ),
            Self::OddStubs { n, d } => write!(
                f,
                "N·D = {n}·{d} is odd (a D-regular graph has N·D/2 edges)"
            ),
            Self::TooManyEdges { n, d } => write!(
                f,
                "N·D = {} is above the limit {MAX_HALF_EDGES} half-edges",
                n * d
            ),
            Self::NotConnected { tries: 0, .. } => write!(
                f,
                "a 1-regular graph is a perfect matching, connected only for N = 2"
            ),
            Self::NotConnected { n, tries, .. } => write!(
                f,
                "no simple connected graph in {tries} random pairings (a random 2-regular \
                 graph is a union of cycles: use ring:{n})"
            ),
        }
    }
}

impl std::error::Error for FamilyError {}

/// A graph of a named family, as the command line's `--graph` writes it.
///
/// ```text
/// ring:N              the ring 1–2–…–N–1 (N ≥ 3): N edges, every degree 2
/// grid:RxC            R rows × C columns, 4-neighbour, not periodic: R(C−1) + C(R−1) edges
/// regular:N,D,SEED    a random D-regular simple connected graph ([`Graph::regular`])
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum GraphSpec {
    /// `ring:N`.
    Ring(usize),
    /// `grid:RxC`.
    Grid(usize, usize),
    /// `regular:N,D,SEED`.
    Regular {
        /// Agents.
        n: usize,
        /// Degree.
        d: usize,
        /// Seed of the generator.
        seed: u64,
    },
}

impl std::str::FromStr for GraphSpec {
    type Err = FamilyError;

    fn from_str(text: &str) -> Result<Self, FamilyError> {
        let bad = || FamilyError::Syntax;
        let (family, rest) = text.trim().split_once(':').ok_or_else(bad)?;
        let num = |s: &str| s.trim().parse::<usize>().map_err(|_| bad());
        let spec = match family.trim() {
            "ring" => Self::Ring(num(rest)?),
            "grid" => {
                let (r, c) = rest.split_once(['x', 'X']).ok_or_else(bad)?;
                Self::Grid(num(r)?, num(c)?)
            }
            "regular" => {
                let parts: Vec<&str> = rest.split(',').collect();
                let [n, d, seed] = parts[..] else {
                    return Err(bad());
                };
                Self::Regular {
                    n: num(n)?,
                    d: num(d)?,
                    seed: seed.trim().parse().map_err(|_| bad())?,
                }
            }
            _ => return Err(bad()),
        };
        spec.check()?;
        Ok(spec)
    }
}

impl GraphSpec {
    /// The number of agents.
    pub fn n(&self) -> usize {
        match *self {
            Self::Ring(n) | Self::Regular { n, .. } => n,
            Self::Grid(r, c) => r.saturating_mul(c),
        }
    }

    /// The checks that need no graph: sizes and, for `regular`, the degree.
    fn check(&self) -> Result<(), FamilyError> {
        let n = self.n();
        if !(2..=MAX_AGENTS).contains(&n) {
            return Err(FamilyError::Agents { n });
        }
        match *self {
            Self::Ring(n) if n < 3 => Err(FamilyError::RingTooSmall { n }),
            Self::Regular { n, d, .. } if d == 0 || d >= n => Err(FamilyError::Degree { n, d }),
            Self::Regular { n, d, .. } if (n * d) % 2 == 1 => Err(FamilyError::OddStubs { n, d }),
            Self::Regular { n, d, .. } if n * d > MAX_HALF_EDGES => {
                Err(FamilyError::TooManyEdges { n, d })
            }
            _ => Ok(()),
        }
    }

    /// Build the graph.
    ///
    /// # Errors
    /// [`FamilyError`] as [`Graph::regular`] gives (ring and grid sizes are checked when the
    /// text is parsed).
    pub fn build(&self) -> Result<Graph, FamilyError> {
        self.check()?;
        Ok(match *self {
            Self::Ring(n) => Graph::ring(n),
            Self::Grid(r, c) => Graph::grid(r, c),
            Self::Regular { n, d, seed } => Graph::regular(n, d, seed)?,
        })
    }
}

/// j uniform in 0..m (m ≥ 1), unbiased (Lemire, "Fast random integer generation in an
/// interval", 2019), from next_u64 only: the sequence is fixed by the pinned generator alone.
fn below(rng: &mut ChaCha8Rng, m: u64) -> u64 {
    let mut x = rng.next_u64();
    let mut w = x as u128 * m as u128;
    if (w as u64) < m {
        let threshold = m.wrapping_neg() % m;
        while (w as u64) < threshold {
            x = rng.next_u64();
            w = x as u128 * m as u128;
        }
    }
    (w >> 64) as u64
}

/// One Steger–Wormald pairing of the n·d half-edges (half-edge h belongs to agent h / d), or
/// `None` when it got stuck (every remaining pair is a loop or a double edge).
fn pair_half_edges(n: usize, d: usize, rng: &mut ChaCha8Rng) -> Option<Vec<(u32, u32)>> {
    let mut free: Vec<u32> = (0..n)
        .flat_map(|v| std::iter::repeat_n(v as u32, d))
        .collect();
    let mut adj = vec![u32::MAX; n * d];
    let mut deg = vec![0usize; n];
    let mut edges = Vec::with_capacity(n * d / 2);
    let adjacent = |adj: &[u32], deg: &[usize], a: u32, b: u32| {
        let a = a as usize;
        adj[a * d..a * d + deg[a]].contains(&b)
    };
    while !free.is_empty() {
        let mut failures = 0;
        let (i, j) = loop {
            let m = free.len() as u64;
            let i = below(rng, m) as usize;
            let j = below(rng, m) as usize;
            let (a, b) = (free[i], free[j]);
            if a != b && !adjacent(&adj, &deg, a, b) {
                break (i, j);
            }
            failures += 1;
            if failures == 256 {
                // Nearly done, or stuck: pick uniformly among the suitable pairs, if any (a
                // large stuck remainder only arises for dense graphs: draw again).
                if free.len() > 2048 {
                    return None;
                }
                let pairs: Vec<(usize, usize)> = (0..free.len())
                    .flat_map(|i| (i + 1..free.len()).map(move |j| (i, j)))
                    .filter(|&(i, j)| free[i] != free[j] && !adjacent(&adj, &deg, free[i], free[j]))
                    .collect();
                if pairs.is_empty() {
                    return None;
                }
                break pairs[below(rng, pairs.len() as u64) as usize];
            }
        };
        let (a, b) = (free[i], free[j]);
        for (u, v) in [(a, b), (b, a)] {
            let u = u as usize;
            adj[u * d + deg[u]] = v;
            deg[u] += 1;
        }
        edges.push((a.min(b), a.max(b)));
        // Remove the larger index first so that the smaller one stays valid.
        free.swap_remove(i.max(j));
        free.swap_remove(i.min(j));
    }
    Some(edges)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn builds_and_refuses() {
        let g = Graph::from_edges(&[(1, 2), (2, 3), (3, 1)]).unwrap();
        assert_eq!(g.n(), 3);
        assert_eq!(g.neighbors(0), &[1, 2]);
        assert_eq!(
            Graph::from_edges(&[(1, 2), (3, 4)]),
            Err(GraphError::Disconnected { agent: 3 })
        );
        assert_eq!(
            Graph::from_edges(&[(1, 3)]),
            Err(GraphError::Missing { agent: 2 })
        );
        assert_eq!(
            Graph::from_edges(&[(1, 1)]),
            Err(GraphError::SelfLoop { agent: 1 })
        );
        assert_eq!(
            Graph::from_edges(&[(1, 2), (2, 1)]),
            Err(GraphError::Duplicate { a: 2, b: 1 })
        );
        assert_eq!(
            Graph::from_edges(&[(0, 1)]),
            Err(GraphError::ZeroIndex { edge: 1 })
        );
        assert_eq!(Graph::from_edges(&[]), Err(GraphError::Empty));
        assert_eq!(
            Graph::from_edges(&[(1, 2), (2, 100_000)]),
            Err(GraphError::Missing { agent: 3 })
        );
        assert_eq!(
            Graph::from_edges(&[(6, 1_000_000_000_000_000_000)]),
            Err(GraphError::TooMany {
                agent: 1_000_000_000_000_000_000
            })
        );
    }

    #[test]
    fn lemire_draw_is_in_range_and_covers_it() {
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let mut seen = [false; 7];
        for _ in 0..1000 {
            seen[below(&mut rng, 7) as usize] = true;
        }
        assert!(seen.iter().all(|s| *s));
        assert_eq!(below(&mut rng, 1), 0);
    }

    fn simple_and_connected(g: &Graph) -> bool {
        let mut seen = std::collections::HashSet::new();
        g.edges()
            .iter()
            .all(|&(a, b)| a != b && seen.insert((a.min(b), a.max(b))))
            && g.connected()
    }

    #[test]
    fn ring_and_grid_have_the_hand_counted_edges_and_degrees() {
        for n in [3, 4, 17, 1000] {
            let g = Graph::ring(n);
            assert_eq!((g.n(), g.edges().len()), (n, n));
            assert!((0..n).all(|i| g.degree(i) == 2));
            assert!(simple_and_connected(&g));
        }
        for (r, c) in [(1, 2), (2, 2), (3, 4), (7, 1), (30, 40)] {
            let g = Graph::grid(r, c);
            assert_eq!(g.n(), r * c);
            assert_eq!(g.edges().len(), r * (c - 1) + c * (r - 1), "{r}x{c}");
            // Corners 2, borders 3, interior 4 (for r, c ≥ 2).
            if r >= 2 && c >= 2 {
                assert_eq!(g.degree(0), 2);
                assert_eq!(g.degree(r * c - 1), 2);
                if r > 2 && c > 2 {
                    assert_eq!(g.max_degree(), 4);
                    assert_eq!(g.degree(c + 1), 4, "agent (1, 1) is interior");
                }
            }
            let degree_sum: usize = (0..g.n()).map(|i| g.degree(i)).sum();
            assert_eq!(degree_sum, 2 * g.edges().len());
            assert!(simple_and_connected(&g));
        }
    }

    #[test]
    fn random_regular_is_regular_simple_connected_and_seeded() {
        for (n, d, seed) in [
            (10, 3, 1),
            (100, 4, 2),
            (1000, 10, 3),
            (12, 11, 4),
            (50, 49, 5),
        ] {
            let g = Graph::regular(n, d, seed).unwrap();
            assert_eq!((g.n(), g.edges().len()), (n, n * d / 2));
            assert!((0..n).all(|i| g.degree(i) == d), "regular:{n},{d},{seed}");
            assert!(simple_and_connected(&g));
            assert_eq!(
                Graph::regular(n, d, seed).unwrap(),
                g,
                "same seed, same graph"
            );
        }
        assert_ne!(
            Graph::regular(1000, 10, 1).unwrap(),
            Graph::regular(1000, 10, 2).unwrap()
        );
        assert_eq!(Graph::regular(2, 1, 0).unwrap().edges(), &[(0, 1)]);
        assert_eq!(
            Graph::regular(7, 3, 1),
            Err(FamilyError::OddStubs { n: 7, d: 3 })
        );
        assert_eq!(
            Graph::regular(5, 5, 1),
            Err(FamilyError::Degree { n: 5, d: 5 })
        );
        assert!(matches!(
            Graph::regular(6, 1, 1),
            Err(FamilyError::NotConnected { tries: 0, .. })
        ));
        assert_eq!(
            Graph::regular(2_000_000, 10, 1),
            Err(FamilyError::Agents { n: 2_000_000 })
        );
        assert_eq!(
            Graph::regular(1_000_000, 40, 1),
            Err(FamilyError::TooManyEdges {
                n: 1_000_000,
                d: 40
            })
        );
    }

    #[test]
    fn random_regular_edges_are_pinned() {
        // Value stability: the pinned generator and the pairing fix this graph forever.
        let g = Graph::regular(8, 3, 7).unwrap();
        let pinned: &[(u32, u32)] = &[
            (0, 2),
            (0, 3),
            (0, 4),
            (1, 5),
            (1, 6),
            (1, 7),
            (2, 5),
            (2, 6),
            (3, 4),
            (3, 7),
            (4, 5),
            (6, 7),
        ];
        assert_eq!(g.edges(), pinned);
    }

    #[test]
    fn specs_parse_and_refuse() {
        assert_eq!("ring:10".parse(), Ok(GraphSpec::Ring(10)));
        assert_eq!(" grid:3x4 ".parse(), Ok(GraphSpec::Grid(3, 4)));
        assert_eq!(
            "regular:100,4,9".parse(),
            Ok(GraphSpec::Regular {
                n: 100,
                d: 4,
                seed: 9
            })
        );
        for bad in [
            "ring",
            "ring:",
            "ring:-3",
            "grid:3",
            "grid:3x",
            "regular:10,3",
            "torus:5",
        ] {
            assert_eq!(bad.parse::<GraphSpec>(), Err(FamilyError::Syntax), "{bad}");
        }
        assert_eq!(
            "ring:2".parse::<GraphSpec>(),
            Err(FamilyError::RingTooSmall { n: 2 })
        );
        assert_eq!(
            "grid:1001x1000".parse::<GraphSpec>(),
            Err(FamilyError::Agents { n: 1_001_000 })
        );
        assert_eq!(
            "grid:3x4".parse::<GraphSpec>().unwrap().build().unwrap(),
            Graph::grid(3, 4)
        );
    }

    #[test]
    fn families() {
        assert_eq!(Graph::ring(5).max_degree(), 2);
        assert_eq!(Graph::grid(3, 4).max_degree(), 4);
        assert_eq!(Graph::grid(3, 4).edges().len(), 3 * 3 + 2 * 4);
        assert_eq!(Graph::path(4).degree(0), 1);
    }
}
