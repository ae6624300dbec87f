//! One step of the programme: the pressure ramp or the evaporation control, the front updates
//! and the forces they set, controlled curing, and the end of the run.

use super::*;

/// What the implicit scheme's driver reads and records through (`solver::implicit`).
impl crate::solver::implicit::SteppedRun for DryingRun {
    fn ended(&self) -> bool {
        self.end.is_some()
    }
    fn pressure(&self) -> f64 {
        self.pressure
    }
    fn current_positions(&self) -> Vec<V2> {
        DryingRun::current_positions(self)
    }
    fn front(&self) -> Option<&Front> {
        self.front.as_ref()
    }
    fn p_max(&self) -> f64 {
        self.options.p_max
    }
    fn next_record_pressure(&self) -> Option<f64> {
        DryingRun::next_record_pressure(self)
    }
    fn steps(&self) -> u64 {
        DryingRun::steps(self)
    }
    /// Places the particles at the equilibrium, takes its front, and records rows, snapshots
    /// and the end as a step of the ramp records them.
    fn settle(
        &mut self,
        pressure: f64,
        positions: &[V2],
        front: Option<Front>,
        entries: &[EntryEvent],
        steps: u64,
        fronts: u64,
    ) -> Result<()> {
        self.engine.place(positions, pressure / self.options.rate, steps)?;
        self.pressure = pressure;
        for event in entries {
            self.note_entry(*event, pressure);
        }
        if let Some(front) = front {
            self.account_water(&front, positions, pressure);
            self.engine.set_external_forces(&front.forces)?;
            for _ in 0..fronts {
                self.engine.record_front_evaluation();
            }
            self.front_positions = positions.to_vec();
            self.front_pressure = pressure;
            self.front = Some(front);
        }
        self.record_if_due(false);
        if self.front.as_ref().is_some_and(|f| f.reached_bottom) {
            self.finish(EndReason::AirReachedBottom);
        } else if pressure >= self.options.p_max {
            self.finish(EndReason::MaxPressure);
        }
        Ok(())
    }
}

impl DryingRun {
    /// Advances at most `max_steps` steps; returns true when the run has ended.
    pub fn advance(&mut self, max_steps: u64) -> Result<bool> {
        let pool = self.engine.pool();
        match pool {
            Some(pool) => pool.install(|| self.advance_here(max_steps)),
            None => self.advance_here(max_steps),
        }
    }

    pub(super) fn advance_here(&mut self, max_steps: u64) -> Result<bool> {
        if let Some(mut driver) = self.implicit.take() {
            // `max_steps` is the implicit scheme's iteration budget for this call.
            let done = driver.advance(self, max_steps);
            self.implicit = Some(driver);
            return done;
        }
        for _ in 0..max_steps {
            if self.end.is_some() {
                return Ok(true);
            }
            self.step()?;
        }
        Ok(self.end.is_some())
    }

    pub(super) fn front_due(&self, pressure: f64, force: bool) -> bool {
        if force || self.front.is_none() {
            return true;
        }
        match self.options.front_update {
            FrontUpdate::EveryStep => true,
            FrontUpdate::EveryKSteps(k) => self.steps_since_front >= k,
            FrontUpdate::Displacement(tol) => {
                let risen = match self.target_deficit() {
                    Some(target) => target > self.front_target * (1.0 + FRONT_PRESSURE_TOLERANCE),
                    None => pressure > self.front_pressure * (1.0 + FRONT_PRESSURE_TOLERANCE),
                };
                risen || max_displacement(&self.current_positions(), &self.front_positions) > tol
            }
        }
    }

    /// Particle centres in input order, m.
    pub fn current_positions(&self) -> Vec<V2> {
        self.engine.in_input_order(&self.engine.particles().position)
    }

    /// The front's view of the mold and the particles at `positions`, the engine's current
    /// ones (input order, m), with the engine's neighbour pairs ([`Self::refresh_near_pairs`]
    /// first).
    pub(super) fn front_input<'a>(&'a self, positions: &'a [V2]) -> FrontInput<'a> {
        let (pairs, build) = &self.near_pairs;
        let fresh = *build == Some(self.engine.neighbor_builds());
        let near_pairs =
            self.engine.listed_gap().filter(|_| fresh).map(|gap| NearPairs { pairs, gap });
        FrontInput {
            positions,
            radii: &self.radii,
            width: self.engine.width(),
            height: self.options.height,
            near_pairs,
        }
    }

    /// The engine's neighbour pairs by id, taken again where the list was rebuilt.
    pub(super) fn refresh_near_pairs(&mut self) {
        let build = self.engine.neighbor_builds();
        if self.near_pairs.1 != Some(build) {
            self.near_pairs = (self.engine.listed_pairs_by_id(), Some(build));
        }
    }

    pub(super) fn rebuild_front(&mut self, pressure: f64) -> Result<()> {
        self.refresh_near_pairs();
        let positions = self.current_positions();
        let input = self.front_input(&positions);
        let front = front::compute(
            &input,
            pressure,
            self.gamma,
            self.options.capillary,
            self.front.as_ref(),
        )?;
        self.account_water(&front, &positions, pressure);
        let entries = front.entry_events.clone();
        self.accept_front(front, positions, pressure, &entries)
    }

    /// Makes `front` the current one: its forces act, its entries are noted.
    pub(super) fn accept_front(
        &mut self,
        front: Front,
        positions: Vec<V2>,
        pressure: f64,
        entries: &[EntryEvent],
    ) -> Result<()> {
        self.engine.set_external_forces(&front.forces)?;
        self.engine.record_front_evaluation();
        self.front_positions = positions;
        self.front_pressure = pressure;
        self.steps_since_front = 0;
        for event in entries {
            self.note_entry(*event, pressure);
        }
        self.front = Some(front);
        Ok(())
    }

    /// Evaporation control: the pressure whose front holds the water that is left (`target` the
    /// deficit, kg/m^2); false if even p_max holds more water than that.
    pub(super) fn solve_front(&mut self, target: f64) -> Result<bool> {
        self.refresh_near_pairs();
        let positions = self.current_positions();
        let input = self.front_input(&positions);
        let (gamma, model, rho) = (self.gamma, self.options.capillary, self.density_water);
        let mut evaluate =
            |p: f64, prev: Option<&Front>| front::compute(&input, p, gamma, model, prev);
        let deficit = |f: &Front| f.water_loss(rho);
        let guess = if self.pressure > 0.0 { self.pressure } else { EVAPORATION_P_MIN };
        let found = pressure_for_deficit(
            &mut evaluate,
            &deficit,
            target,
            guess,
            self.front.as_ref(),
            EVAPORATION_P_MIN,
            self.options.p_max,
        )?;
        let Some(found) = found else { return Ok(false) };
        self.search_evaluations += found.evaluations as u64;
        if let Some(curing) = self.options.programme.curing {
            // Relative curing rewets before air enters: a step that would reach the threshold
            // or open a throat is not taken, and the rewetting starts from the current state.
            let next_entry = self.front.as_ref().and_then(|f| f.next_entry_pressure());
            if curing.relative_to_entry
                && self.rewetting.is_none()
                && (!found.entry_events.is_empty()
                    || found.pressure >= curing.start_pressure(next_entry))
            {
                self.start_rewetting(curing)?;
                return Ok(true);
            }
        }
        for &p in &found.jumps {
            self.jumps.push((p, self.steps()));
        }
        self.pressure = found.pressure;
        self.evaporated = target;
        self.front_target = target;
        self.accept_front(found.front, positions, found.pressure, &found.entry_events)?;
        if let Some(curing) = self.options.programme.curing {
            self.cure(curing)?;
        }
        Ok(true)
    }

    /// Controlled curing: rewetting starts when the pressure reaches the threshold and ends when
    /// it has fallen to `rewet_to`. While it lasts, water is added at the surface at
    /// `curing.rewet_rate` instead of evaporating. The refilling rule: the drainage marks are
    /// cleared when it starts, so every pore the front leaves to water refills.
    pub(super) fn cure(&mut self, curing: Curing) -> Result<()> {
        let now = self.real_time();
        let next_entry = self.front.as_ref().and_then(|f| f.next_entry_pressure());
        match self.rewetting {
            None if self.pressure >= curing.start_pressure(next_entry) => {
                self.start_rewetting(curing)?;
            }
            Some((start, before, deficit)) if self.pressure <= curing.end_pressure(before) => {
                self.rewetting = None;
                let Control::Evaporation { rate } = self.options.programme.control else {
                    return Ok(());
                };
                self.schedule = (now, self.evaporated, rate);
                self.rewets.push(Rewet {
                    step: self.steps(),
                    time: start,
                    duration: now - start,
                    pressure_before: before,
                    pressure_after: self.pressure,
                    water_added: (deficit - self.evaporated).max(0.0),
                });
                self.push_row();
            }
            _ => {}
        }
        Ok(())
    }

    /// Starts a rewetting at the current pressure: water is added from now on, and the front is
    /// built afresh with its drainage marks cleared (the refilling rule).
    fn start_rewetting(&mut self, curing: Curing) -> Result<()> {
        let now = self.real_time();
        self.rewetting = Some((now, self.pressure, self.evaporated));
        self.schedule = (now, self.evaporated, -curing.rewet_rate);
        self.push_row();
        self.refresh_near_pairs();
        let positions = self.current_positions();
        let input = self.front_input(&positions);
        let front =
            front::compute(&input, self.pressure, self.gamma, self.options.capillary, None)?;
        let p = self.pressure;
        self.accept_front(front, positions, p, &[])
    }

    pub(super) fn step(&mut self) -> Result<()> {
        if let Some(target) = self.target_deficit() {
            return self.step_evaporation(target);
        }
        let pressure = self.options.rate * self.pseudo_time();
        self.pressure = pressure;
        let row_due = pressure >= self.next_curve_pressure;
        let snapshot_due = self.record_queue.last().is_some_and(|&p| pressure >= p);
        if pressure > 0.0 && self.front_due(pressure, row_due || snapshot_due) {
            self.rebuild_front(pressure)?;
        }
        self.record_if_due(false);
        if let Some(front) = &self.front {
            if front.reached_bottom {
                self.finish(EndReason::AirReachedBottom);
                return Ok(());
            }
        }
        if pressure >= self.options.p_max {
            self.finish(EndReason::MaxPressure);
            return Ok(());
        }
        self.engine.step()?;
        self.steps_since_front += 1;
        self.watch_particles();
        Ok(())
    }

    pub(super) fn step_evaporation(&mut self, target: f64) -> Result<()> {
        let row_due = target >= self.next_curve_water;
        let snapshot_due = self.record_queue.last().is_some_and(|&p| self.pressure >= p);
        if target > 0.0
            && self.front_due(self.pressure, row_due || snapshot_due)
            && !self.solve_front(target)?
        {
            self.pressure = self.options.p_max;
            self.finish(EndReason::MaxPressure);
            return Ok(());
        }
        self.record_if_due(false);
        if self.front.as_ref().is_some_and(|f| f.reached_bottom) {
            self.finish(EndReason::AirReachedBottom);
            return Ok(());
        }
        if self.options.programme.time_max.is_some_and(|t| self.real_time() >= t) {
            self.finish(EndReason::TimeLimit);
            return Ok(());
        }
        self.engine.step()?;
        self.steps_since_front += 1;
        self.watch_particles();
        Ok(())
    }

    pub(super) fn finish(&mut self, reason: EndReason) {
        self.end = Some(End { reason, pressure: self.pressure, step: self.steps() });
        if self.last_row_step != Some(self.steps()) {
            self.push_row();
        }
        if self.snapshots.last().map(|s| s.pressure) != Some(self.pressure) {
            self.push_snapshot(self.pressure);
        }
        if self.movie_every.is_some() && self.last_frame_step != Some(self.steps()) {
            self.push_frame();
        }
    }
}
