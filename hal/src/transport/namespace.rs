//! Per-run namespaces: every iceoryx2 resource of a run (node monitors, service descriptions,
//! shared-memory segments, event channels) carries the run's file-name prefix, so two runs with
//! identical service names never see each other, nor any other iceoryx2 user (default prefix
//! `iox2_`).

use std::format;
use std::string::{String, ToString};
use std::sync::atomic::{AtomicU32, Ordering};
use std::time::{SystemTime, UNIX_EPOCH};

use iceoryx2::config::Config;
use iceoryx2::prelude::{FileName, SemanticString};

use super::error::TransportError;

/// Start of every namespace prefix; distinguishes this project's files from other iceoryx2 users.
pub const NAMESPACE_PREFIX: &str = "flexwing_";
/// Longest accepted run id. iceoryx2 appends a 32-hex-digit service hash and a suffix to the
/// prefix to form file names, which must stay well below the 255-byte file-name limit.
pub const MAX_RUN_ID_LEN: usize = 64;

/// The namespace of one run, built from a validated run id.
///
/// The iceoryx2 `global.prefix` becomes `flexwing_<run_id>_`. All processes of a run (plant,
/// flight software, runner) must build their namespace from the same run id; the runner passes
/// it to its children (command line or environment).
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub struct RunNamespace {
    run_id: String,
    prefix: String,
}

/// Per-process counter that keeps [`RunNamespace::unique`] ids distinct within one process.
static UNIQUE_COUNTER: AtomicU32 = AtomicU32::new(0);

impl RunNamespace {
    /// The namespace of run `run_id`: 1 to [`MAX_RUN_ID_LEN`] ASCII letters, digits, `-` or `_`
    /// (characters that are valid in file names everywhere and need no quoting).
    pub fn new(run_id: &str) -> Result<Self, TransportError> {
        let invalid = |reason| TransportError::InvalidRunId {
            run_id: run_id.to_string(),
            reason,
        };
        if run_id.is_empty() {
            return Err(invalid("empty"));
        }
        if run_id.len() > MAX_RUN_ID_LEN {
            return Err(invalid("longer than MAX_RUN_ID_LEN (64) bytes"));
        }
        if !run_id
            .bytes()
            .all(|b| b.is_ascii_alphanumeric() || b == b'-' || b == b'_')
        {
            return Err(invalid(
                "only ASCII letters, digits, '-' and '_' are allowed",
            ));
        }
        let prefix = format!("{NAMESPACE_PREFIX}{run_id}_");
        // Validate once here so that `config()` cannot fail later.
        FileName::new(prefix.as_bytes()).map_err(|_| invalid("not a valid file-name prefix"))?;
        Ok(Self {
            run_id: run_id.to_string(),
            prefix,
        })
    }

    /// A namespace no other run uses: `<tag>-<pid>-<time>-<counter>`. Meant for tests and ad-hoc
    /// runs; `tag` follows the rules of [`RunNamespace::new`] and is cut to 24 bytes.
    pub fn unique(tag: &str) -> Result<Self, TransportError> {
        let tag = tag.get(..tag.len().min(24)).unwrap_or(tag);
        let pid = std::process::id();
        let nanos = SystemTime::now()
            .duration_since(UNIX_EPOCH)
            .map(|d| d.subsec_nanos() ^ (d.as_secs() as u32))
            .unwrap_or(0);
        let n = UNIQUE_COUNTER.fetch_add(1, Ordering::Relaxed);
        Self::new(&format!("{tag}-{pid:x}-{nanos:x}-{n}"))
    }

    /// The run id this namespace was built from.
    pub fn run_id(&self) -> &str {
        &self.run_id
    }

    /// The iceoryx2 file-name prefix of this namespace (`flexwing_<run_id>_`).
    pub fn prefix(&self) -> &str {
        &self.prefix
    }

    /// The iceoryx2 configuration of this namespace: iceoryx2's built-in defaults (not a
    /// system-wide config file, so every process of a run agrees) with `global.prefix` set.
    pub fn config(&self) -> Config {
        let mut config = Config::default();
        if let Ok(prefix) = FileName::new(self.prefix.as_bytes()) {
            config.global.prefix = prefix;
        }
        config
    }
}

impl core::fmt::Display for RunNamespace {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(&self.run_id)
    }
}
