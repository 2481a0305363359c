//! The (2,3) pebble game of Jacobs & Hendrickson (J. Comput. Phys. 137, 346, 1997) for
//! generic 2D central-force (bar-joint) networks.
//!
//! Every node carries two pebbles, its two degrees of freedom. An independent bond is
//! covered by one pebble of one of its ends, which orients it (tail -> head). A new bond
//! `(u, v)` is independent exactly when four pebbles can be gathered on `u` and `v`
//! (Laman: no subgraph on `n'` nodes may hold more than `2 n' - 3` independent bonds);
//! pebbles move by reversing a directed path from a node holding a free pebble.
//! Otherwise the bond is redundant (it overconstrains a rigid region) and leaves the
//! pebbles as they were.
//!
//! Right after an independent bond is covered its ends hold exactly three free pebbles.
//! With those pinned, a node `w` is rigid with the bond iff no free pebble can reach it,
//! i.e. iff the nodes reachable from `w` along directed bonds hold no free pebble except
//! the pinned ones (Jacobs-Hendrickson's rigid-cluster test, in the reachability form
//! of Lee & Streinu's component detection). [`PebbleGame::rigid_component`] collects
//! those nodes without moving any pebble.

use std::collections::VecDeque;

/// Marker of a free pebble in a node's pebble slots.
const FREE: u32 = u32::MAX;

/// Classification of a node during one rigid-component search.
const UNKNOWN: u8 = 0;
const RIGID: u8 = 1;
const FLOPPY: u8 = 2;

/// The pebble game on `n` nodes: the directed graph of independent bonds.
#[derive(Clone, Debug)]
pub struct PebbleGame {
    /// Per node, the heads of the independent bonds its two pebbles cover (`FREE` when
    /// the pebble is free).
    pebbles: Vec<[u32; 2]>,
    /// Per node, the other ends of its independent bonds (both orientations), to find
    /// the bonds pointing into a node.
    independent_neighbours: Vec<Vec<u32>>,
    /// Number of independent bonds.
    independent: usize,
    /// Nodes visited by all searches so far (a machine-independent cost measure).
    search_steps: u64,
    /// Search scratch: a node is visited in the current search iff `visit[n] == epoch`.
    visit: Vec<u32>,
    epoch: u32,
    /// Breadth-first parents of the pebble search.
    parent: Vec<u32>,
    queue: VecDeque<u32>,
    /// Rigid-component scratch: `class[n]` is meaningful iff `class_epoch[n] == component_epoch`.
    class: Vec<u8>,
    class_epoch: Vec<u32>,
    component_epoch: u32,
    stack: Vec<(u32, u8)>,
    visited_in_dfs: Vec<u32>,
}

impl PebbleGame {
    /// A network of `n_nodes` nodes and no bonds: `2 n` free pebbles.
    pub fn new(n_nodes: usize) -> PebbleGame {
        assert!(n_nodes < FREE as usize, "too many nodes for u32 indices");
        PebbleGame {
            pebbles: vec![[FREE, FREE]; n_nodes],
            independent_neighbours: vec![Vec::new(); n_nodes],
            independent: 0,
            search_steps: 0,
            visit: vec![0; n_nodes],
            epoch: 0,
            parent: vec![FREE; n_nodes],
            queue: VecDeque::new(),
            class: vec![UNKNOWN; n_nodes],
            class_epoch: vec![0; n_nodes],
            component_epoch: 0,
            stack: Vec::new(),
            visited_in_dfs: Vec::new(),
        }
    }

    /// Number of nodes.
    pub fn n_nodes(&self) -> usize {
        self.pebbles.len()
    }

    /// Number of independent bonds accepted so far.
    pub fn independent_bonds(&self) -> usize {
        self.independent
    }

    /// Nodes visited by all pebble searches and rigid-component searches so far: the
    /// cost of the game apart from bookkeeping, independent of the machine.
    pub fn search_steps(&self) -> u64 {
        self.search_steps
    }

    /// Floppy modes `2 N - (independent bonds)`, the free pebbles. This counts the
    /// three rigid-body motions of a generic planar framework (the pebble game treats
    /// periodic bonds as ordinary edges, so a rigid network still shows 3).
    pub fn floppy_modes(&self) -> usize {
        2 * self.n_nodes() - self.independent
    }

    /// Free pebbles on node `n` (0, 1 or 2).
    pub fn free_pebbles(&self, n: u32) -> usize {
        self.pebbles[n as usize]
            .iter()
            .filter(|&&p| p == FREE)
            .count()
    }

    fn next_epoch(&mut self) -> u32 {
        self.epoch = self.epoch.wrapping_add(1);
        if self.epoch == 0 {
            self.visit.iter_mut().for_each(|v| *v = 0);
            self.epoch = 1;
        }
        self.epoch
    }

    /// Offer the bond `(u, v)`. Returns true and covers it when it is independent;
    /// returns false (pebbles possibly rearranged, counts unchanged) when redundant.
    pub fn insert(&mut self, u: u32, v: u32) -> bool {
        assert_ne!(u, v, "a bond needs two distinct nodes");
        while self.free_pebbles(u) < 2 {
            if !self.fetch_pebble(u, v) {
                return false;
            }
        }
        while self.free_pebbles(v) < 2 {
            if !self.fetch_pebble(v, u) {
                return false;
            }
        }
        self.cover(u, v);
        true
    }

    /// Cover the independent bond `tail -> head` with a free pebble of `tail`.
    fn cover(&mut self, tail: u32, head: u32) {
        let slot = self.pebbles[tail as usize]
            .iter()
            .position(|&p| p == FREE)
            .expect("the tail of a new bond holds a free pebble");
        self.pebbles[tail as usize][slot] = head;
        self.independent_neighbours[tail as usize].push(head);
        self.independent_neighbours[head as usize].push(tail);
        self.independent += 1;
    }

    /// Cover the bond `(u, v)`, known to be independent (its ends share no rigid
    /// cluster), with a free pebble of one end, `prefer` first, fetching one to `prefer`
    /// only when neither end has any. Any orientation of an independent set with at most
    /// two bonds per node is a valid pebble covering, so this skips the four-pebble test
    /// (whose searches, from a node deep in a large rigid cluster, cross that cluster).
    pub fn insert_independent(&mut self, u: u32, v: u32, prefer: u32) {
        assert!(
            u != v && (prefer == u || prefer == v),
            "bond ({u}, {v}) preferring {prefer}"
        );
        let other = if prefer == u { v } else { u };
        let tail = if self.free_pebbles(prefer) > 0 {
            prefer
        } else if self.free_pebbles(other) > 0 {
            other
        } else if self.fetch_pebble(prefer, other) {
            prefer
        } else {
            assert!(
                self.fetch_pebble(other, prefer),
                "bond ({u}, {v}) said independent has no pebble to cover it"
            );
            other
        };
        let head = if tail == u { v } else { u };
        self.cover(tail, head);
    }

    /// Bring one free pebble to `target` along a directed path (breadth first, so the
    /// path is shortest), never entering `blocked` (whose pebbles are being gathered
    /// too). Returns false when no free pebble is reachable.
    fn fetch_pebble(&mut self, target: u32, blocked: u32) -> bool {
        let epoch = self.next_epoch();
        self.visit[target as usize] = epoch;
        self.visit[blocked as usize] = epoch;
        self.queue.clear();
        self.queue.push_back(target);
        while let Some(x) = self.queue.pop_front() {
            self.search_steps += 1;
            for slot in 0..2 {
                let y = self.pebbles[x as usize][slot];
                if y == FREE || self.visit[y as usize] == epoch {
                    continue;
                }
                self.visit[y as usize] = epoch;
                self.parent[y as usize] = x;
                if self.free_pebbles(y) > 0 {
                    self.reverse_path(target, y);
                    return true;
                }
                self.queue.push_back(y);
            }
        }
        false
    }

    /// Move a free pebble from `source` to `target` by reversing the search-tree path
    /// `target -> ... -> source`.
    fn reverse_path(&mut self, target: u32, source: u32) {
        let mut head = source;
        while head != target {
            let tail = self.parent[head as usize];
            // `head` spends a free pebble on the bond, now oriented head -> tail ...
            let free = self.pebbles[head as usize]
                .iter()
                .position(|&p| p == FREE)
                .expect("path head has a free pebble");
            self.pebbles[head as usize][free] = tail;
            // ... and `tail` gets back the pebble that covered tail -> head.
            let used = self.pebbles[tail as usize]
                .iter()
                .position(|&p| p == head)
                .expect("path bond is covered by its tail");
            self.pebbles[tail as usize][used] = FREE;
            head = tail;
        }
    }

    /// Gather free pebbles until the nodes `pin_a, pin_b` hold three together (any two
    /// nodes can: at most one bond's worth of their four degrees of freedom is fixed
    /// by the rest, Lee & Streinu 2008). Panics if the game's invariants are broken.
    pub fn pin_three(&mut self, pin_a: u32, pin_b: u32) {
        while self.free_pebbles(pin_a) + self.free_pebbles(pin_b) < 3 {
            let gained = (self.free_pebbles(pin_a) < 2 && self.fetch_pebble(pin_a, pin_b))
                || (self.free_pebbles(pin_b) < 2 && self.fetch_pebble(pin_b, pin_a));
            assert!(
                gained,
                "cannot gather three pebbles on nodes {pin_a}, {pin_b}"
            );
        }
    }

    /// Start a new classification (forget every node's rigid/floppy mark).
    pub fn begin_classification(&mut self) {
        self.component_epoch = self.component_epoch.wrapping_add(1);
        if self.component_epoch == 0 {
            self.class_epoch.iter_mut().for_each(|c| *c = 0);
            self.component_epoch = 1;
        }
    }

    /// The nodes rigid with the independent bond `(u, v)` that was just inserted,
    /// `u` and `v` first, appended to `out` (see [`PebbleGame::rigid_component_with`]).
    pub fn rigid_component(&mut self, u: u32, v: u32, out: &mut Vec<u32>) {
        self.rigid_component_with(u, v, &|_| Prior::Unknown, out);
    }

    /// The nodes rigid with the pinned pair `(u, v)` (three free pebbles on them, as
    /// [`PebbleGame::insert`] leaves a fresh independent bond or
    /// [`PebbleGame::pin_three`] arranges), `u` and `v` first, appended to `out`.
    ///
    /// Search: breadth first backwards from `u, v` along bonds pointing into rigid
    /// nodes; each candidate is classified by a depth-first search forward for an
    /// unpinned free pebble. A search that fails marks everything it reached rigid
    /// (their reach is inside its reach); one that succeeds marks its stack floppy.
    /// `prior` may declare nodes known to be floppy (never entered) or rigid (dead
    /// ends, not listed in `out`). Cost: proportional to the rigid cluster plus the
    /// floppy region explored.
    pub fn rigid_component_with(
        &mut self,
        u: u32,
        v: u32,
        prior: &dyn Fn(u32) -> Prior,
        out: &mut Vec<u32>,
    ) {
        assert_eq!(
            self.free_pebbles(u) + self.free_pebbles(v),
            3,
            "rigid_component needs three pebbles pinned on the pair"
        );
        self.begin_classification();
        let start = out.len();
        for n in [u, v] {
            self.set_class(n, RIGID);
            out.push(n);
        }
        self.grow_rigid_set(prior, out, start);
    }

    /// Extend the rigid nodes `out[start..]` of the current classification by every
    /// node with a directed path (bonds oriented by the pebbles) into them that is
    /// rigid with the pins: breadth first backwards, each candidate classified by
    /// [`PebbleGame::is_rigid_with_pins`]'s search. New rigid nodes are appended.
    pub fn grow_rigid_set(
        &mut self,
        prior: &dyn Fn(u32) -> Prior,
        out: &mut Vec<u32>,
        start: usize,
    ) {
        let mut next = start;
        while next < out.len() {
            let x = out[next];
            next += 1;
            for k in 0..self.independent_neighbours[x as usize].len() {
                let w = self.independent_neighbours[x as usize][k];
                if self.class_of(w, prior) != UNKNOWN || !self.pebbles[w as usize].contains(&x) {
                    continue;
                }
                self.classify(w, prior, out);
            }
        }
    }

    /// Is `w` rigid with the currently pinned pebbles (none reachable from it)? Part of
    /// a classification begun with [`PebbleGame::begin_classification`] after pinning;
    /// every node found rigid on the way is appended to `out` (with `w` when rigid).
    pub fn is_rigid_with_pins(
        &mut self,
        w: u32,
        prior: &dyn Fn(u32) -> Prior,
        out: &mut Vec<u32>,
    ) -> bool {
        match self.class_of(w, prior) {
            RIGID => return true,
            FLOPPY => return false,
            _ => {}
        }
        self.classify(w, prior, out);
        self.class_of(w, prior) == RIGID
    }

    fn class_of(&self, n: u32, prior: &dyn Fn(u32) -> Prior) -> u8 {
        if self.class_epoch[n as usize] == self.component_epoch {
            self.class[n as usize]
        } else {
            match prior(n) {
                Prior::Unknown => UNKNOWN,
                Prior::Rigid => RIGID,
                Prior::Floppy => FLOPPY,
            }
        }
    }

    fn set_class(&mut self, n: u32, c: u8) {
        self.class_epoch[n as usize] = self.component_epoch;
        self.class[n as usize] = c;
    }

    /// Depth-first search forward from `w` for a free pebble (pinned nodes are rigid,
    /// hence dead ends). Rigid: every node reached is appended to `out`.
    fn classify(&mut self, w: u32, prior: &dyn Fn(u32) -> Prior, out: &mut Vec<u32>) {
        let epoch = self.next_epoch();
        self.visited_in_dfs.clear();
        self.stack.clear();
        self.visit[w as usize] = epoch;
        self.visited_in_dfs.push(w);
        if self.free_pebbles(w) > 0 {
            self.set_class(w, FLOPPY);
            return;
        }
        self.stack.push((w, 0));
        let mut found = false;
        while let Some(top) = self.stack.last_mut() {
            let (x, slot) = *top;
            if slot == 2 {
                self.stack.pop();
                continue;
            }
            top.1 += 1;
            let y = self.pebbles[x as usize][slot as usize];
            if y == FREE {
                continue;
            }
            if self.visit[y as usize] == epoch {
                continue;
            }
            match self.class_of(y, prior) {
                RIGID => continue,
                FLOPPY => {
                    found = true;
                    break;
                }
                _ => {}
            }
            self.visit[y as usize] = epoch;
            self.visited_in_dfs.push(y);
            self.search_steps += 1;
            if self.free_pebbles(y) > 0 {
                self.set_class(y, FLOPPY);
                found = true;
                break;
            }
            self.stack.push((y, 0));
        }
        if found {
            for k in 0..self.stack.len() {
                let x = self.stack[k].0;
                self.set_class(x, FLOPPY);
            }
        } else {
            for k in 0..self.visited_in_dfs.len() {
                let x = self.visited_in_dfs[k];
                self.set_class(x, RIGID);
                out.push(x);
            }
        }
    }
}

/// What is known of a node before a rigid-component search (from the rigid clusters
/// already found).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Prior {
    /// To be found by the search.
    Unknown,
    /// Rigid with the pins: a dead end of the search, not reported.
    Rigid,
    /// Not rigid with the pins: never entered.
    Floppy,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn counts_on_small_frameworks() {
        // Triangle: 3 independent, 3 floppy (rigid-body) modes.
        let mut g = PebbleGame::new(3);
        assert!(g.insert(0, 1) && g.insert(1, 2) && g.insert(2, 0));
        assert_eq!(g.floppy_modes(), 3);
        // A double bond is redundant.
        assert!(!g.insert(1, 0));
        // K4: the sixth bond is redundant.
        let mut k4 = PebbleGame::new(4);
        let bonds = [(0, 1), (0, 2), (0, 3), (1, 2), (1, 3), (2, 3)];
        let accepted: Vec<bool> = bonds.iter().map(|&(a, b)| k4.insert(a, b)).collect();
        assert_eq!(accepted, [true, true, true, true, true, false]);
        assert_eq!(k4.floppy_modes(), 3);
    }

    #[test]
    fn rigid_component_of_triangle_and_dangling_bond() {
        let mut g = PebbleGame::new(4);
        let mut out = Vec::new();
        assert!(g.insert(0, 1));
        g.rigid_component(0, 1, &mut out);
        assert_eq!(out, [0, 1]);
        assert!(g.insert(1, 2));
        assert!(g.insert(2, 0));
        out.clear();
        g.rigid_component(2, 0, &mut out);
        out.sort();
        assert_eq!(out, [0, 1, 2]);
        assert!(g.insert(2, 3));
        out.clear();
        g.rigid_component(2, 3, &mut out);
        assert_eq!(out, [2, 3]);
    }
}
