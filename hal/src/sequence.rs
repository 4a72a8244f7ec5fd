//! Sequence-number monitoring: every gap, duplicate or reordering of a message stream is
//! detected and counted (iceoryx2 drops the oldest sample on subscriber-buffer overflow; a serial
//! link drops corrupted frames).

/// What one observed sequence number means relative to the previous ones.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SequenceEvent {
    /// The first message seen.
    First,
    /// Exactly the next number.
    InOrder,
    /// Numbers were skipped: `missing` messages lost.
    Gap {
        /// How many sequence numbers were skipped.
        missing: u32,
    },
    /// The same number as the previous message.
    Duplicate,
    /// A number older than the previous one (reordered or replayed).
    Stale,
}

/// Counts of stream anomalies since creation.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct SequenceMonitor {
    last: Option<u32>,
    /// Messages observed.
    pub received: u64,
    /// Total sequence numbers skipped.
    pub missing: u64,
    /// Duplicates observed.
    pub duplicates: u64,
    /// Older-than-last numbers observed.
    pub stale: u64,
}

impl SequenceMonitor {
    /// A monitor that has seen nothing.
    pub const fn new() -> Self {
        Self {
            last: None,
            received: 0,
            missing: 0,
            duplicates: 0,
            stale: 0,
        }
    }

    /// A monitor that expects the stream to start at `first_seq`, so that messages lost before
    /// the first one received are counted too (a stream whose numbers start at 0 uses
    /// `expecting(0)`).
    pub const fn expecting(first_seq: u32) -> Self {
        Self {
            last: Some(first_seq.wrapping_sub(1)),
            received: 0,
            missing: 0,
            duplicates: 0,
            stale: 0,
        }
    }

    /// Record `seq` and classify it. Sequence numbers wrap modulo 2³²; a forward jump of less
    /// than 2³¹ is a gap, anything else stale.
    pub fn observe(&mut self, seq: u32) -> SequenceEvent {
        self.received = self.received.saturating_add(1);
        let Some(last) = self.last else {
            self.last = Some(seq);
            return SequenceEvent::First;
        };
        let step = seq.wrapping_sub(last);
        if step == 0 {
            self.duplicates = self.duplicates.saturating_add(1);
            SequenceEvent::Duplicate
        } else if step == 1 {
            self.last = Some(seq);
            SequenceEvent::InOrder
        } else if step < 1 << 31 {
            self.last = Some(seq);
            let missing = step - 1;
            self.missing = self.missing.saturating_add(u64::from(missing));
            SequenceEvent::Gap { missing }
        } else {
            self.stale = self.stale.saturating_add(1);
            SequenceEvent::Stale
        }
    }

    /// The last in-order (or gap-closing) sequence number, if any.
    pub fn last(&self) -> Option<u32> {
        self.last
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn classifies_gaps_duplicates_and_stale_numbers() {
        let mut m = SequenceMonitor::new();
        assert_eq!(m.observe(10), SequenceEvent::First);
        assert_eq!(m.observe(11), SequenceEvent::InOrder);
        assert_eq!(m.observe(11), SequenceEvent::Duplicate);
        assert_eq!(m.observe(15), SequenceEvent::Gap { missing: 3 });
        assert_eq!(m.observe(12), SequenceEvent::Stale);
        assert_eq!(m.observe(16), SequenceEvent::InOrder);
        assert_eq!((m.received, m.missing, m.duplicates, m.stale), (6, 3, 1, 1));
    }

    #[test]
    fn an_expecting_monitor_counts_losses_before_the_first_message() {
        let mut m = SequenceMonitor::expecting(0);
        assert_eq!(m.observe(3), SequenceEvent::Gap { missing: 3 });
        assert_eq!(m.observe(4), SequenceEvent::InOrder);
        let mut n = SequenceMonitor::expecting(0);
        assert_eq!(n.observe(0), SequenceEvent::InOrder);
        assert_eq!(n.missing, 0);
    }

    #[test]
    fn wraps_modulo_two_to_the_32() {
        let mut m = SequenceMonitor::new();
        m.observe(u32::MAX);
        assert_eq!(m.observe(0), SequenceEvent::InOrder);
        assert_eq!(m.observe(2), SequenceEvent::Gap { missing: 1 });
    }
}
