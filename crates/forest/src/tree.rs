//! One decision tree as trained: a compact pre-order node array that predicts from raw f64
//! values, and the structural check a loaded model must pass. Growing it is [`crate::grow`].

use serde::{Deserialize, Serialize};

/// Marks a leaf in [`Node`]'s feature slot.
pub(crate) const LEAF: u32 = u32::MAX;

/// A node: (feature or [`LEAF`], index of the right child, threshold or leaf P(positive)).
/// The left child of node `i` is `i + 1` (pre-order), rows with `x[feature] <= threshold` go
/// left. A tuple so the JSON model stays compact (`[f, right, value]`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub(crate) struct Node(pub(crate) u32, pub(crate) u32, pub(crate) f64);

/// One node of a trained tree as exporters see it. Nodes are in pre-order: a split at index
/// `i` sends rows with `x[feature] <= threshold` to node `i + 1` and the rest (NaN included) to
/// node `right`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum NodeView {
    Split {
        feature: usize,
        threshold: f64,
        right: usize,
    },
    /// P(positive) of the rows that reach the leaf.
    Leaf { probability: f64 },
}

/// A trained tree.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(transparent)]
pub(crate) struct Tree {
    pub(crate) nodes: Vec<Node>,
}

impl Tree {
    /// The fraction of positive (weighted) training rows in the leaf `row` falls into.
    #[inline]
    pub(crate) fn proba(&self, row: &[f64]) -> f64 {
        let mut index = 0usize;
        loop {
            let Node(feature, right, value) = self.nodes[index];
            if feature == LEAF {
                return value;
            }
            index = if row[feature as usize] <= value {
                index + 1
            } else {
                right as usize
            };
        }
    }

    pub(crate) fn node_count(&self) -> usize {
        self.nodes.len()
    }

    /// The nodes in stored (pre-order) order, for exporters.
    pub(crate) fn views(&self) -> impl ExactSizeIterator<Item = NodeView> + '_ {
        self.nodes.iter().map(|&Node(feature, right, value)| {
            if feature == LEAF {
                NodeView::Leaf { probability: value }
            } else {
                NodeView::Split {
                    feature: feature as usize,
                    threshold: value,
                    right: right as usize,
                }
            }
        })
    }

    /// Checks a loaded tree can be walked without going out of bounds or looping: children
    /// come after their parent, features exist, leaf values are probabilities.
    pub(crate) fn check(&self, features: usize) -> Result<(), String> {
        let len = self.nodes.len();
        if len == 0 {
            return Err("a tree has no nodes".into());
        }
        for (index, &Node(feature, right, value)) in self.nodes.iter().enumerate() {
            if feature == LEAF {
                if !(0.0..=1.0).contains(&value) {
                    return Err(format!("leaf {index} has probability {value}"));
                }
                continue;
            }
            let right = right as usize;
            if feature as usize >= features || right <= index + 1 || right >= len {
                return Err(format!(
                    "node {index} (feature {feature}, right child {right}) points outside the tree"
                ));
            }
            if !value.is_finite() {
                return Err(format!("node {index} has threshold {value}"));
            }
        }
        Ok(())
    }
}
