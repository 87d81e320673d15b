//! The simulated gripper: parallel jaws whose opening moves at a constant speed toward the
//! commanded width. What they catch is the cell's business (`cell::world`): the controller stops
//! the jaws at a caught box's width with [`Gripper::stop_at`].

/// Gripper parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GripperOptions {
    /// Widest opening, mm (default 80).
    pub max_opening: f64,
    /// Jaw speed, mm/s (default 100): a full stroke takes 0.8 s.
    pub speed: f64,
    /// Opening at the start of a run, mm (default: fully open).
    pub initial_opening: f64,
}

impl Default for GripperOptions {
    fn default() -> Self {
        GripperOptions {
            max_opening: 80.0,
            speed: 100.0,
            initial_opening: 80.0,
        }
    }
}

/// What the jaws are commanded to do.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum GripCommand {
    /// Move to this opening, mm.
    To(f64),
    /// Valves off: the jaws stay where they are and go slack.
    Relax,
}

/// The jaws' state.
#[derive(Debug, Clone, PartialEq)]
pub struct Gripper {
    options: GripperOptions,
    opening: f64,
    target: f64,
    /// A command given by OPEN / CLOSE / RELAX, carried out when the next motion starts.
    pending: Option<GripCommand>,
}

impl Gripper {
    /// Jaws at the initial opening, at rest.
    pub fn new(options: GripperOptions) -> Self {
        let opening = options.initial_opening.clamp(0.0, options.max_opening);
        Gripper {
            options,
            opening,
            target: opening,
            pending: None,
        }
    }

    /// The parameters.
    pub fn options(&self) -> &GripperOptions {
        &self.options
    }

    /// Current opening, mm.
    pub fn opening(&self) -> f64 {
        self.opening
    }

    /// Whether the jaws are still moving.
    pub fn is_moving(&self) -> bool {
        self.opening != self.target
    }

    /// The opening the jaws are moving to, mm.
    pub fn target(&self) -> f64 {
        self.target
    }

    /// The jaws meet a part `width` mm wide: they stop there, at rest.
    pub fn stop_at(&mut self, width: f64) {
        let width = width.clamp(0.0, self.options.max_opening);
        self.opening = width;
        self.target = width;
    }

    /// Remembers a command for the start of the next motion (OPEN, CLOSE, RELAX).
    pub fn set_pending(&mut self, command: GripCommand) {
        self.pending = Some(command);
    }

    /// The pending command, taken (the next motion starts now).
    pub fn take_pending(&mut self) -> Option<GripCommand> {
        self.pending.take()
    }

    /// Carries out a command now; a width is clamped to the jaws' range.
    pub fn command(&mut self, command: GripCommand) {
        match command {
            GripCommand::To(width) => self.target = width.clamp(0.0, self.options.max_opening),
            GripCommand::Relax => self.target = self.opening,
        }
    }

    /// Advances the jaws by one period of `dt` seconds. Returns true when they came to rest in
    /// this period.
    pub fn tick(&mut self, dt: f64) -> bool {
        if !self.is_moving() {
            return false;
        }
        let step = self.options.speed * dt;
        let gap = self.target - self.opening;
        if gap.abs() <= step + 1e-9 {
            self.opening = self.target;
            true
        } else {
            self.opening += step.copysign(gap);
            false
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn full_close_takes_stroke_over_speed() {
        // 80 mm at 100 mm/s = 0.8 s = 200 periods of 4 ms.
        let mut g = Gripper::new(GripperOptions::default());
        g.command(GripCommand::To(0.0));
        let mut periods = 0;
        while !g.tick(0.004) {
            periods += 1;
            assert!(periods < 1000);
        }
        assert_eq!(periods + 1, 200);
        assert_eq!(g.opening(), 0.0);
    }

    #[test]
    fn widths_are_clamped_and_relax_stops() {
        let mut g = Gripper::new(GripperOptions::default());
        g.command(GripCommand::To(500.0));
        assert!(!g.is_moving());
        g.command(GripCommand::To(40.0));
        g.tick(0.1);
        assert!((g.opening() - 70.0).abs() < 1e-9);
        g.command(GripCommand::Relax);
        assert!(!g.is_moving());
    }

    #[test]
    fn jaws_stopped_by_a_part_are_at_rest_at_its_width() {
        let mut g = Gripper::new(GripperOptions::default());
        g.command(GripCommand::To(0.0));
        g.tick(0.3);
        g.stop_at(50.0);
        assert!(!g.is_moving());
        assert_eq!((g.opening(), g.target()), (50.0, 50.0));
        assert!(!g.tick(0.004));
    }
}
