//! A contact between two bodies, and how a motion is cut into steps.

use std::fmt;

/// Two bodies that touch: a link and an obstacle, or two links.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Contact {
    /// A link of the arm.
    pub link: String,
    /// An obstacle of the scene, or another link.
    pub other: String,
    /// Whether `other` is a link (self-collision).
    pub other_is_link: bool,
}

impl fmt::Display for Contact {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let what = if self.other_is_link { "link" } else { "obstacle" };
        write!(f, "link `{}` touches {what} `{}`", self.link, self.other)
    }
}

/// Into how many equal parts a motion is cut so that none is longer than `resolution`.
pub(crate) fn segments(a: &[f64], b: &[f64], resolution: f64) -> usize {
    let d = a.iter().zip(b).map(|(x, y)| (x - y) * (x - y)).sum::<f64>().sqrt();
    ((d / resolution).ceil() as usize).max(1)
}

/// 0..=n in the order ends first, then midpoints of ever finer halvings: 0, n, n/2, n/4, 3n/4…
pub(crate) fn halving_order(n: usize) -> impl Iterator<Item = usize> {
    let mut seen = vec![false; n + 1];
    let mut out = Vec::with_capacity(n + 1);
    let mut push = |i: usize, out: &mut Vec<usize>| {
        if !seen[i] {
            seen[i] = true;
            out.push(i);
        }
    };
    push(0, &mut out);
    push(n, &mut out);
    let mut stride = n.next_power_of_two();
    while stride > 1 {
        let half = stride / 2;
        let mut i = half;
        while i < n {
            push(i, &mut out);
            i += stride;
        }
        stride = half;
    }
    out.into_iter()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_halving_order_visits_every_step_once() {
        for n in [1, 2, 3, 7, 8, 33] {
            let mut v: Vec<usize> = halving_order(n).collect();
            assert_eq!(v[..2], [0, n]);
            v.sort();
            assert_eq!(v, (0..=n).collect::<Vec<_>>());
        }
    }
}
