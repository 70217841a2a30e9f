//! Attackers and the budget of Assumption 1 (being written).
