//! The mode machine: Standby → Normal → HoldLast → Safe and back to Normal after a run of
//! healthy frames.

use hal::messages::ControllerMode;

/// Frame counts of the mode logic.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ModeConfig {
    /// N: at most this many consecutive frames in HoldLast; the next unhealthy frame enters
    /// Safe. 0 goes to Safe on the first unhealthy frame.
    pub hold_frames: u32,
    /// Healthy frames in Normal after which the hold budget is refilled (so that intermittent
    /// faults, alternating bad and good frames, still end in Safe after N held frames); values
    /// below 1 are treated as 1.
    pub hold_budget_reset_frames: u32,
    /// M: consecutive healthy frames needed to leave Safe (and Standby) for Normal; values below
    /// 1 are treated as 1.
    pub recovery_frames: u32,
}

impl ModeConfig {
    /// Project values: hold 5 frames, refill the budget after 50 healthy frames, recover after
    /// 50 healthy frames (at a 10-Hz control rate: 0.5 s, 5 s, 5 s).
    pub const SEED: Self = Self {
        hold_frames: 5,
        hold_budget_reset_frames: 50,
        recovery_frames: 50,
    };
}

/// The mode state machine (`docs/theory/controller.md, Part D`, "Mode logic").
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ModeMachine {
    config: ModeConfig,
    mode: ControllerMode,
    /// Frames held since the budget was last refilled.
    held: u32,
    /// Consecutive healthy frames (recovery run in Safe/Standby, refill run in Normal).
    healthy_run: u32,
}

impl ModeMachine {
    /// Standby with zero hold and recovery counts, in `const` contexts (storage, replaced
    /// before use).
    pub(crate) const fn blank() -> Self {
        Self {
            config: ModeConfig {
                hold_frames: 0,
                hold_budget_reset_frames: 0,
                recovery_frames: 0,
            },
            mode: ControllerMode::Standby,
            held: 0,
            healthy_run: 0,
        }
    }

    /// A machine in Standby.
    pub const fn new(config: ModeConfig) -> Self {
        Self {
            config,
            mode: ControllerMode::Standby,
            held: 0,
            healthy_run: 0,
        }
    }

    /// Current mode.
    pub fn mode(&self) -> ControllerMode {
        self.mode
    }

    /// Frames held since the hold budget was last refilled.
    pub fn held_frames(&self) -> u32 {
        self.held
    }

    /// Current run of consecutive healthy frames.
    pub fn healthy_run(&self) -> u32 {
        self.healthy_run
    }

    /// The configuration.
    pub fn config(&self) -> &ModeConfig {
        &self.config
    }

    /// Advance by one frame. `engaged`: a mission is active (otherwise Standby). Returns the new
    /// mode.
    pub fn step(&mut self, healthy: bool, engaged: bool) -> ControllerMode {
        let recovery = self.config.recovery_frames.max(1);
        if !engaged {
            self.mode = ControllerMode::Standby;
            self.held = 0;
            self.healthy_run = if healthy {
                self.healthy_run.saturating_add(1)
            } else {
                0
            };
            return self.mode;
        }
        match self.mode {
            ControllerMode::Standby | ControllerMode::Safe => {
                if healthy {
                    self.healthy_run = self.healthy_run.saturating_add(1);
                    if self.healthy_run >= recovery {
                        self.mode = ControllerMode::Normal;
                        self.held = 0;
                        self.healthy_run = 0;
                    }
                } else {
                    self.healthy_run = 0;
                }
            }
            ControllerMode::Normal | ControllerMode::HoldLast => {
                if healthy {
                    self.mode = ControllerMode::Normal;
                    self.healthy_run = self.healthy_run.saturating_add(1);
                    if self.healthy_run >= self.config.hold_budget_reset_frames.max(1) {
                        self.held = 0;
                    }
                } else {
                    self.fault();
                }
            }
        }
        self.mode
    }

    /// Count a fault in the current frame while in Normal or HoldLast (an unhealthy input, or an
    /// inversion that gave nothing usable): HoldLast if the hold budget allows, else Safe. No
    /// effect in Standby or Safe except resetting the healthy run.
    pub fn fault(&mut self) -> ControllerMode {
        self.healthy_run = 0;
        if matches!(self.mode, ControllerMode::Normal | ControllerMode::HoldLast) {
            if self.held < self.config.hold_frames {
                self.held += 1;
                self.mode = ControllerMode::HoldLast;
            } else {
                self.mode = ControllerMode::Safe;
            }
        }
        self.mode
    }
}
