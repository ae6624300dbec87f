//! Friction in the engine, when the material asks for it (`Material::friction` > 0): the spin of
//! each disk, the tangential history of each listed pair and mold face, and the pair pass that
//! adds the tangential forces to the central ones (physics: `crate::forces::friction`).
//!
//! Determinism is kept as in the central pass: a pair's new tangential force is a function of its
//! old one, the positions, the velocities and the step, so the part that owns the pair's j
//! recomputes the same bits the owner of i writes; each particle sums its contacts in pair-list
//! order, then its faces. Sums over particles (dissipation) run in index order.
//!
//! The history is updated once per step: by the force pass after a step, with that step's slip.
//! Every other force pass (construction, restart, `place`) holds it (a zero slip leaves a force
//! inside Coulomb's limit unchanged, bit for bit), so a restored engine rebuilds the same forces.

use super::*;
use crate::forces::damping::{damped_spin, spin_dissipated_energy};
use crate::forces::faces::face_gaps;
use crate::forces::friction::{
    coulomb_limit, moment_of_inertia, slip_rate, spring_energy, tangential_update,
    TANGENTIAL_MODE_FACTOR,
};
use crate::neighbors::Pair;
use crate::restart::{Reader, Writer};

/// A particle's torque (N m) and the energy its contacts dissipated by sliding (J) in one pass.
#[derive(Debug, Clone, Copy, Default)]
pub(super) struct SpinSum {
    pub(super) torque: f64,
    pub(super) dissipated: f64,
}

#[derive(Debug, Clone)]
pub(super) struct Friction {
    mu: f64,
    /// k_t / k_n: the tangential spring follows the contact's normal stiffness |dF/da|.
    ratio: f64,
    /// Angular velocities w(t - dt/2), rad/s, storage order (counter-clockwise positive).
    pub(super) spin: Vec<f64>,
    spin_next: Vec<f64>,
    /// Moments of inertia, kg m^2, and their inverses.
    inertia: Vec<f64>,
    inverse_inertia: Vec<f64>,
    /// Tangential force on each listed pair's i along t = perp(n), N (pair-list order).
    pub(super) pair_history: Vec<f64>,
    pair_history_next: Vec<f64>,
    /// The same between each particle and the left, right and bottom faces, N.
    pub(super) face_history: Vec<[f64; 3]>,
    face_history_next: Vec<[f64; 3]>,
    /// This pass's torques and sliding losses.
    pub(super) sums: Vec<SpinSum>,
}

impl Friction {
    /// The friction state for `particles` at rest, or `None` for a frictionless material.
    pub(super) fn for_material(material: &Material, particles: &Particles) -> Option<Friction> {
        if material.friction <= 0.0 {
            return None;
        }
        let n = particles.len();
        let inertia: Vec<f64> = particles
            .mass
            .iter()
            .zip(&particles.radius)
            .map(|(&m, &r)| moment_of_inertia(m, r))
            .collect();
        Some(Friction {
            mu: material.friction,
            ratio: material.tangential_stiffness_ratio,
            spin: vec![0.0; n],
            spin_next: vec![0.0; n],
            inverse_inertia: inertia.iter().map(|i| 1.0 / i).collect(),
            inertia,
            pair_history: Vec::new(),
            pair_history_next: Vec::new(),
            face_history: vec![[0.0; 3]; n],
            face_history_next: vec![[0.0; 3]; n],
            sums: vec![SpinSum::default(); n],
        })
    }

    /// The history carried over to a rebuilt pair list (both lists are sorted by (i, j)); a pair
    /// that left the list had left contact long before.
    pub(super) fn follow_rebuild(&mut self, old_pairs: &[(u32, u32)], new_pairs: &[Pair]) {
        let old = std::mem::take(&mut self.pair_history);
        let mut carried = vec![0.0; new_pairs.len()];
        let mut k = 0;
        for (&(i, j), &f) in old_pairs.iter().zip(&old) {
            if f == 0.0 {
                continue;
            }
            while k < new_pairs.len() && (new_pairs[k].i, new_pairs[k].j) < (i, j) {
                k += 1;
            }
            if k < new_pairs.len() && (new_pairs[k].i, new_pairs[k].j) == (i, j) {
                carried[k] = f;
            }
        }
        self.pair_history = carried;
        self.pair_history_next = vec![0.0; new_pairs.len()];
    }

    /// The spin update of one step (Eq. 9's damping acts on spin as on translation); returns the
    /// energy the damping removed, J.
    pub(super) fn spin_step(&mut self, alpha: f64, h: f64) -> f64 {
        let mut dissipated = 0.0;
        for i in 0..self.spin.len() {
            let w = self.spin[i];
            let w_new = damped_spin(w, self.sums[i].torque, self.inverse_inertia[i], alpha, h);
            if alpha > 0.0 {
                dissipated += spin_dissipated_energy(alpha, self.inertia[i], w, w_new, h);
            }
            self.spin_next[i] = w_new;
        }
        std::mem::swap(&mut self.spin, &mut self.spin_next);
        dissipated
    }

    /// After a force pass: the new history becomes the current one; returns the sliding losses
    /// of the pass, J (summed in index order).
    pub(super) fn commit(&mut self) -> f64 {
        std::mem::swap(&mut self.pair_history, &mut self.pair_history_next);
        std::mem::swap(&mut self.face_history, &mut self.face_history_next);
        self.sums.iter().map(|s| s.dissipated).sum()
    }

    /// Rotational kinetic energy at the current time (half a kick from the stored half-step
    /// spin) and the energy stored in the tangential springs, J.
    pub(super) fn energy(
        &self,
        law: &InterparticleLaw,
        pairs: &[Pair],
        (position, radius): (&[V2], &[f64]),
        width: f64,
        (alpha, half): (f64, f64),
    ) -> (f64, f64) {
        let mut kinetic = 0.0;
        for i in 0..self.spin.len() {
            let w = damped_spin(
                self.spin[i],
                self.sums[i].torque,
                self.inverse_inertia[i],
                alpha,
                half,
            );
            kinetic += 0.5 * self.inertia[i] * w * w;
        }
        let mut stored = 0.0;
        // Each spring at the stiffness it has now (it follows the contact's normal stiffness).
        for (p, &f) in pairs.iter().zip(&self.pair_history) {
            if f != 0.0 {
                let gap = (position[p.j as usize] - position[p.i as usize]).norm() - p.radius_sum;
                let k_n = law.force(gap, p.effective_radius).1.abs();
                stored += spring_energy(f, self.ratio * k_n);
            }
        }
        for (i, faces) in self.face_history.iter().enumerate() {
            let gaps = face_gaps(position[i], radius[i], width);
            for (&f, (gap, _)) in faces.iter().zip(gaps) {
                if f != 0.0 {
                    stored += spring_energy(f, self.ratio * law.face(gap, radius[i]).1.abs());
                }
            }
        }
        (kinetic, stored)
    }

    /// FIRE's share of the power from spin, sum of torque x spin, W.
    /// The inputs of a force pass and one output part per part of the particles (`part_starts`
    /// [0, .., n], the pairs cut where the particles are).
    #[allow(clippy::too_many_arguments)]
    pub(super) fn pass_parts<'a>(
        &'a mut self,
        law: &'a InterparticleLaw,
        list: &'a NeighborList,
        kinematics: (&'a [V2], &'a [V2], &'a [f64]),
        width: f64,
        (pairs, faces): (bool, bool),
        slip_interval: f64,
        part_starts: &[usize],
    ) -> (FrictionInputs<'a>, Vec<FrictionPart<'a>>) {
        let Friction {
            mu,
            ratio,
            spin,
            pair_history,
            pair_history_next,
            face_history,
            face_history_next,
            sums,
            ..
        } = self;
        let (position, velocity, radius) = kinematics;
        let pairs = pairs && !list.pair_starts.is_empty();
        let inputs = FrictionInputs {
            law,
            list,
            position,
            velocity,
            radius,
            spin,
            pair_history,
            face_history,
            width,
            pairs,
            faces,
            mu: *mu,
            ratio: *ratio,
            slip_interval,
        };
        let pair_cuts: Vec<usize> = if pairs {
            part_starts.iter().map(|&s| list.pair_starts[s] as usize).collect()
        } else {
            vec![0; part_starts.len()]
        };
        let outputs = split_at_starts(part_starts, sums)
            .into_iter()
            .zip(split_at_starts(&pair_cuts, pair_history_next))
            .zip(split_at_starts(part_starts, face_history_next))
            .map(|(((_, spin_sums), (_, pair_history)), (_, face_history))| FrictionPart {
                spin_sums,
                pair_history,
                face_history,
            })
            .collect();
        (inputs, outputs)
    }

    /// Spin and history back to rest (a state placed by a solver).
    pub(super) fn reset(&mut self) {
        self.stop();
        self.pair_history.iter_mut().for_each(|f| *f = 0.0);
        self.face_history.iter_mut().for_each(|f| *f = [0.0; 3]);
    }

    pub(super) fn power(&self) -> f64 {
        self.spin.iter().zip(&self.sums).map(|(w, s)| w * s.torque).sum()
    }

    pub(super) fn stop(&mut self) {
        self.spin.iter_mut().for_each(|w| *w = 0.0);
    }

    pub(super) fn write_state(&self, w: &mut Writer) {
        w.f64s(&self.spin);
        w.f64s(&self.pair_history);
        let faces: Vec<f64> = self.face_history.iter().flatten().copied().collect();
        w.f64s(&faces);
    }

    /// Reads what [`Friction::write_state`] wrote, for a pair list of `pairs` pairs.
    pub(super) fn read_state(&mut self, r: &mut Reader<'_>, pairs: usize) -> Result<()> {
        let spin = r.f64s()?;
        let history = r.f64s()?;
        let faces = r.f64s()?;
        let n = self.spin.len();
        if spin.len() != n || history.len() != pairs || faces.len() != 3 * n {
            return Err(Error::invalid(
                "restart",
                "the saved friction state does not fit this run (particle or pair counts differ)",
            ));
        }
        self.spin = spin;
        self.pair_history = history;
        self.pair_history_next = vec![0.0; pairs];
        self.face_history = faces.chunks(3).map(|c| [c[0], c[1], c[2]]).collect();
        Ok(())
    }
}

/// What the frictional pair pass reads.
pub(super) struct FrictionInputs<'a> {
    pub(super) law: &'a InterparticleLaw,
    pub(super) list: &'a NeighborList,
    pub(super) position: &'a [V2],
    pub(super) velocity: &'a [V2],
    pub(super) radius: &'a [f64],
    pub(super) spin: &'a [f64],
    pub(super) pair_history: &'a [f64],
    pub(super) face_history: &'a [[f64; 3]],
    pub(super) width: f64,
    /// Whether the pair list is in use (the interparticle effect) and the faces act.
    pub(super) pairs: bool,
    pub(super) faces: bool,
    pub(super) mu: f64,
    pub(super) ratio: f64,
    /// The interval the slip rates act over: the step just taken, or 0 to hold the history.
    pub(super) slip_interval: f64,
}

/// One part's outputs of the frictional pass (particles [start, start + sums.len())).
pub(super) struct FrictionPart<'a> {
    pub(super) spin_sums: &'a mut [SpinSum],
    /// The new history of the pairs listed from the part.
    pub(super) pair_history: &'a mut [f64],
    pub(super) face_history: &'a mut [[f64; 3]],
}

/// A contact's central plus tangential force on i (N), the stiffness Eq. 8 sees (N/m), its new
/// tangential force (N) and the energy its sliding dissipated (J).
struct Contact {
    force: V2,
    stiffness: f64,
    tangential: f64,
    dissipated: f64,
}

/// The central law and the tangential spring of one listed pair; `None` when it neither
/// interacts nor has a history to let go of.
#[inline(always)]
fn frictional_pair(inp: &FrictionInputs<'_>, p: &Pair, previous: f64) -> Option<Contact> {
    let (i, j) = (p.i as usize, p.j as usize);
    let d = inp.position[j] - inp.position[i];
    let distance_squared = d.norm_squared();
    let reach = p.radius_sum + inp.law.cutoff();
    if previous == 0.0 && distance_squared > reach * reach * (1.0 + 1e-9) {
        return None;
    }
    let distance = distance_squared.sqrt();
    let (f_n, k_n) = inp.law.force(distance - p.radius_sum, p.effective_radius);
    let n = if distance > 0.0 { d / distance } else { V2::new(1.0, 0.0) };
    let t = V2::new(-n.y, n.x);
    let k_t = inp.ratio * k_n.abs();
    let limit = coulomb_limit(inp.mu, f_n);
    let rate = slip_rate(
        (inp.velocity[j] - inp.velocity[i]).dot(&t),
        inp.spin[i],
        inp.radius[i],
        inp.spin[j],
        inp.radius[j],
    );
    let (tangential, dissipated) =
        tangential_update(previous, k_t, rate * inp.slip_interval, limit);
    let tangential_stiffness = if limit > 0.0 { TANGENTIAL_MODE_FACTOR * k_t } else { 0.0 };
    Some(Contact {
        force: n * f_n + t * tangential,
        stiffness: larger(k_n.abs(), tangential_stiffness),
        tangential,
        dissipated,
    })
}

/// The frictional pair pass of the particles [start, start + sums.len()): central and tangential
/// pair forces, then the faces' tangential forces (their central ones come from the kernel), in
/// the order of `pair_sums_of_part`.
pub(super) fn frictional_sums_of_part(
    inp: &FrictionInputs<'_>,
    start: usize,
    sums: &mut [PairSum],
    out: FrictionPart<'_>,
) {
    let end = start + sums.len();
    let list = inp.list;
    sums.fill(PairSum::default());
    out.spin_sums.fill(SpinSum::default());
    let below = if inp.pairs { list.pair_starts[start] } else { 0 };
    if below > 0 {
        for k in start..end {
            for &code in list.entries_of(k) {
                let index = code >> 1;
                if index >= below {
                    break;
                }
                let p = &list.pairs[index as usize];
                if let Some(c) = frictional_pair(inp, p, inp.pair_history[index as usize]) {
                    sums[k - start].add(c.force * -1.0, c.stiffness);
                    let s = &mut out.spin_sums[k - start];
                    s.torque += inp.radius[k] * c.tangential;
                    s.dissipated += 0.5 * c.dissipated;
                }
            }
        }
    }
    let listed: &[Pair] = if inp.pairs { list.pairs_from(start..end) } else { &[] };
    let first = if inp.pairs { list.pair_starts[start] as usize } else { 0 };
    for (offset, p) in listed.iter().enumerate() {
        let (i, j) = (p.i as usize, p.j as usize);
        match frictional_pair(inp, p, inp.pair_history[first + offset]) {
            Some(c) => {
                out.pair_history[offset] = c.tangential;
                sums[i - start].add(c.force, c.stiffness);
                let s = &mut out.spin_sums[i - start];
                s.torque += inp.radius[i] * c.tangential;
                s.dissipated += 0.5 * c.dissipated;
                if j < end {
                    sums[j - start].add(c.force * -1.0, c.stiffness);
                    let s = &mut out.spin_sums[j - start];
                    s.torque += inp.radius[j] * c.tangential;
                    s.dissipated += 0.5 * c.dissipated;
                }
            }
            None => out.pair_history[offset] = 0.0,
        }
    }
    for k in start..end {
        let new = &mut out.face_history[k - start];
        *new = [0.0; 3];
        if !inp.faces {
            continue;
        }
        let r = inp.radius[k];
        for (face, (gap, towards)) in
            face_gaps(inp.position[k], r, inp.width).into_iter().enumerate()
        {
            let previous = inp.face_history[k][face];
            if previous == 0.0 && gap >= inp.law.cutoff() {
                continue;
            }
            let (f_n, k_n) = inp.law.face(gap, r);
            let k_t = inp.ratio * k_n.abs();
            let t = V2::new(-towards.y, towards.x);
            let rate = slip_rate(-inp.velocity[k].dot(&t), inp.spin[k], r, 0.0, 0.0);
            let limit = coulomb_limit(inp.mu, f_n);
            let (tangential, dissipated) =
                tangential_update(previous, k_t, rate * inp.slip_interval, limit);
            new[face] = tangential;
            let stiffness = if limit > 0.0 { TANGENTIAL_MODE_FACTOR * k_t } else { 0.0 };
            sums[k - start].add(t * tangential, stiffness);
            let s = &mut out.spin_sums[k - start];
            s.torque += r * tangential;
            s.dissipated += dissipated;
        }
    }
}
