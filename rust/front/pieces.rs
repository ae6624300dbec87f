//! Exposed pieces: the parts of an obstacle boundary outside every cover, each with the vertex
//! keys of the covers it starts and ends at. Stage 1 (`covers`) computes them, stage 2
//! (`arrangement`) chains them into loops; both read them from here.

use std::f64::consts::TAU;

use super::geometry::{wrap, Cover, Key};
use crate::error::{Error, Result};

/// One exposed piece of an obstacle boundary, from parameter `s0` to `s1` (s1 >= s0).
#[derive(Debug, Clone, Copy)]
pub struct Piece {
    pub obstacle: u32,
    pub s0: f64,
    pub s1: f64,
    pub start: Key,
    pub end: Key,
    /// A whole circle with nothing touching it (no vertices).
    pub whole: bool,
}

/// Exposed pieces of circle `id` given its covered intervals (sorted and merged here);
/// `blocks` is scratch space, reused between calls.
pub fn exposed_circle(
    id: u32,
    covers: &mut [Cover],
    blocks: &mut Vec<Cover>,
    out: &mut Vec<Piece>,
) {
    if covers.is_empty() {
        out.push(Piece {
            obstacle: id,
            s0: 0.0,
            s1: TAU,
            start: (id, id),
            end: (id, id),
            whole: true,
        });
        return;
    }
    if covers.iter().any(|c| c.end - c.start >= TAU) {
        return;
    }
    for c in covers.iter_mut() {
        let len = c.end - c.start;
        c.start = wrap(c.start);
        c.end = c.start + len;
    }
    covers.sort_by(|a, b| a.start.total_cmp(&b.start).then(a.entry.cmp(&b.entry)));
    // Merge linearly, then fold the last block's wrap-around into the first blocks.
    blocks.clear();
    for c in covers.iter() {
        match blocks.last_mut() {
            Some(b) if c.start <= b.end => {
                if c.end > b.end {
                    b.end = c.end;
                    b.exit = c.exit;
                }
            }
            _ => blocks.push(*c),
        }
    }
    let mut first = 0;
    loop {
        let last = blocks.len() - 1;
        if first >= last {
            break;
        }
        if blocks[last].end - TAU >= blocks[first].start {
            if blocks[first].end + TAU > blocks[last].end {
                blocks[last].end = blocks[first].end + TAU;
                blocks[last].exit = blocks[first].exit;
            }
            first += 1;
        } else {
            break;
        }
    }
    let blocks = &blocks[first..];
    let last = blocks[blocks.len() - 1];
    if last.end - blocks[0].start >= TAU && blocks.len() == 1 {
        return;
    }
    if blocks.len() == 1 && last.end - last.start >= TAU {
        return;
    }
    for k in 0..blocks.len() {
        let a = blocks[k];
        let (next_start, next_entry) = if k + 1 < blocks.len() {
            (blocks[k + 1].start, blocks[k + 1].entry)
        } else {
            (blocks[0].start + TAU, blocks[0].entry)
        };
        if next_start > a.end || (next_start == a.end && a.exit != next_entry) {
            out.push(Piece {
                obstacle: id,
                s0: a.end,
                s1: next_start,
                start: a.exit,
                end: next_entry,
                whole: false,
            });
        }
    }
}

/// Exposed pieces of line `id` (parameter range [t0, t1]) given its covered intervals.
pub fn exposed_line(
    id: u32,
    t0: f64,
    t1: f64,
    end_keys: (Key, Key),
    covers: &mut Vec<Cover>,
    out: &mut Vec<Piece>,
) -> Result<()> {
    let inf = f64::INFINITY;
    if t0 > -inf {
        covers.push(Cover { start: -inf, end: t0, entry: (id, id), exit: end_keys.0 });
    }
    if t1 < inf {
        covers.push(Cover { start: t1, end: inf, entry: end_keys.1, exit: (id, id) });
    }
    covers.sort_by(|a, b| a.start.total_cmp(&b.start).then(a.entry.cmp(&b.entry)));
    let mut reach = -inf;
    let mut reach_exit: Option<Key> = None;
    for c in covers.iter() {
        if c.start > reach {
            match reach_exit {
                Some(k) => out.push(Piece {
                    obstacle: id,
                    s0: reach,
                    s1: c.start,
                    start: k,
                    end: c.entry,
                    whole: false,
                }),
                None => {
                    return Err(Error::simulation(
                        "front",
                        None,
                        None,
                        "an unbounded free boundary line (internal)",
                    ));
                }
            }
        }
        if c.end > reach || reach_exit.is_none() {
            reach = c.end;
            reach_exit = Some(c.exit);
        }
    }
    if reach < inf {
        return Err(Error::simulation(
            "front",
            None,
            None,
            "an unbounded free boundary line (internal)",
        ));
    }
    Ok(())
}
