//! The communication topology 𝒢 = (𝒱, ℰ): undirected, connected, agents numbered 1..n as in
//! the paper (stored 0-based), in compressed adjacency form so that Nᵢ is a slice.
//!
//! ```text
//! aveⁱ(x) = Σ_{j∈Nᵢ} (xʲ − xⁱ)        V(x) = ½ xᵀLx = ½ Σ_{{i,j}∈ℰ} (xⁱ − xʲ)²
//! ```
//! (sec:Multi-Agent-Consensus-Problem.)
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

    /// The edges, 0-based, in input order.
    pub fn edges(&self) -> &[(u32, u32)] {
        &self.edges
    }

    /// The largest degree.
    pub fn max_degree(&self) -> usize {
        (0..self.n()).map(|i| self.degree(i)).max().unwrap_or(0)
    }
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
    fn families() {
        assert_eq!(Graph::ring(5).max_degree(), 2);
        assert_eq!(Graph::grid(3, 4).max_degree(), 4);
        assert_eq!(Graph::grid(3, 4).edges().len(), 3 * 3 + 2 * 4);
        assert_eq!(Graph::path(4).degree(0), 1);
    }
}
