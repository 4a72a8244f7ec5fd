//! `fuzz-accept`: the fuzz acceptance command. Runs `--cases` cases of every interface (or of
//! those given with `--only`), each interface in worker processes, and prints per interface
//! the cases run, panics, property violations, aborts and hangs, and the time taken. Exit 0
//! when every case passed, 1 on any finding, 2 on bad arguments or a broken fixture.
//!
//! ```text
//! cargo run --release -p fuzz-accept -- --cases 1000000          # the acceptance run
//! cargo run --release -p fuzz-accept -- --only codec --case 123  # show one case
//! ```

use clap::{Parser, Subcommand};
use fuzz_accept::{Context, Interface, Outcome, Show, install_panic_recorder, run_case};
use std::collections::BTreeMap;
use std::io::{BufRead, BufReader, Read, Write};
use std::process::{Command, ExitCode, Stdio};
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

/// Cases between two progress checkpoints of a worker.
const CHECKPOINT_CASES: u64 = 1024;
/// Aborts and hangs after which an interface's run stops (each costs a worker restart).
const MAX_FATAL_PER_INTERFACE: usize = 20_000;

#[derive(Parser, Debug)]
#[command(
    name = "fuzz-accept",
    about = "Fuzz acceptance: seeded structure-aware cases for every input interface",
    after_help = "Exit codes: 0 every case passed; 1 a panic, property violation, abort or \
                  hang; 2 bad arguments or a broken fixture."
)]
struct Args {
    /// Cases per interface.
    #[arg(long, default_value_t = 1_000_000)]
    cases: u64,
    /// Seed of every case generator (case n of an interface depends only on seed and n).
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Only these interfaces (repeatable; default: all).
    #[arg(long, value_enum)]
    only: Vec<Interface>,
    /// Interfaces run at the same time (default: the number of available cores).
    #[arg(long)]
    jobs: Option<usize>,
    /// A case running longer than this is a hang (s).
    #[arg(long, default_value_t = 10.0)]
    case_timeout_s: f64,
    /// Address-space cap of a worker (MiB): an input that makes the code under test allocate
    /// beyond it is reported as an abort with its case number.
    #[arg(long, default_value_t = 512)]
    memory_cap_mib: u64,
    /// Also write the report as JSON to this file.
    #[arg(long)]
    json: Option<std::path::PathBuf>,
    /// Run only case N of the one `--only` interface, in this process, printing its input.
    #[arg(long)]
    case: Option<u64>,
    #[command(subcommand)]
    worker: Option<Worker>,
}

#[derive(Subcommand, Debug)]
enum Worker {
    /// Internal: run cases [from, to) of one interface and report on stdout.
    #[command(hide = true)]
    Worker {
        #[arg(long, value_enum)]
        interface: Interface,
        #[arg(long)]
        from: u64,
        #[arg(long)]
        to: u64,
        #[arg(long)]
        seed: u64,
        #[arg(long)]
        case_timeout_s: f64,
        #[arg(long)]
        memory_cap_mib: u64,
        /// File the number of the running case is written to (read after a crash).
        #[arg(long)]
        progress_file: std::path::PathBuf,
    },
}

fn one_line(s: &str) -> String {
    s.replace('\n', "\\n")
}

/// Cap the worker's address space so a runaway allocation fails instead of exhausting the
/// machine.
fn cap_address_space(bytes: u64) {
    let limit = libc::rlimit {
        rlim_cur: bytes,
        rlim_max: bytes,
    };
    // SAFETY: setrlimit reads the struct passed by reference and changes only this process's
    // own limit.
    let rc = unsafe { libc::setrlimit(libc::RLIMIT_AS, &limit) };
    if rc != 0 {
        eprintln!("warning: setrlimit(RLIMIT_AS) failed; worker runs without a memory cap");
    }
}

static CURRENT_CASE: AtomicU64 = AtomicU64::new(0);
/// Milliseconds since the worker's start at which the current case began (`u64::MAX`: idle).
static CASE_STARTED_MS: AtomicU64 = AtomicU64::new(u64::MAX);

fn worker(
    interface: Interface,
    range: std::ops::Range<u64>,
    seed: u64,
    timeout_s: f64,
    progress_file: &std::path::Path,
) -> ExitCode {
    use std::os::unix::fs::FileExt;
    install_panic_recorder();
    let t0 = Instant::now();
    let ctx = Context::new();
    if let Err(e) = ctx.prepare(interface) {
        eprintln!("{e}");
        return ExitCode::from(2);
    }
    let progress = match std::fs::File::create(progress_file) {
        Ok(f) => f,
        Err(e) => {
            eprintln!("fixture: cannot write {}: {e}", progress_file.display());
            return ExitCode::from(2);
        }
    };
    let setup_s = t0.elapsed().as_secs_f64();
    let timeout_ms = (timeout_s * 1e3) as u64;
    std::thread::spawn(move || {
        loop {
            std::thread::sleep(Duration::from_millis(50));
            let started = CASE_STARTED_MS.load(Ordering::SeqCst);
            let now = t0.elapsed().as_millis() as u64;
            if started != u64::MAX && now.saturating_sub(started) > timeout_ms {
                let n = CURRENT_CASE.load(Ordering::SeqCst);
                eprintln!("fatal {n} hang: still running after {timeout_s} s");
                std::process::exit(86);
            }
        }
    });
    let out = std::io::stdout();
    let mut out = out.lock();
    let _ = writeln!(out, "setup 0 {setup_s}");
    let (mut steps, mut accepted) = (0u64, 0u64);
    let t1 = Instant::now();
    for n in range.clone() {
        // One small write per case: after an abort the parent reads which case it was and
        // the figures of the cases before it.
        let mut record = [0u8; 24];
        record[..8].copy_from_slice(&n.to_le_bytes());
        record[8..16].copy_from_slice(&steps.to_le_bytes());
        record[16..].copy_from_slice(&accepted.to_le_bytes());
        let _ = progress.write_at(&record, 0);
        CURRENT_CASE.store(n, Ordering::SeqCst);
        CASE_STARTED_MS.store(t0.elapsed().as_millis() as u64, Ordering::SeqCst);
        let outcome = run_case(&ctx, seed, interface, n, Show(false));
        CASE_STARTED_MS.store(u64::MAX, Ordering::SeqCst);
        match outcome {
            Outcome::Pass(s) => {
                steps += s.steps;
                accepted += u64::from(s.accepted);
            }
            Outcome::Violation(m) => {
                let _ = writeln!(out, "violation {n} {}", one_line(&m));
                let _ = out.flush();
            }
            Outcome::Panic(m) => {
                let _ = writeln!(out, "panic {n} {}", one_line(&m));
                let _ = out.flush();
            }
        }
        if (n + 1) % CHECKPOINT_CASES == 0 {
            let _ = writeln!(
                out,
                "ckpt {} {steps} {accepted} {}",
                n + 1,
                t1.elapsed().as_secs_f64()
            );
            let _ = out.flush();
        }
    }
    let _ = writeln!(
        out,
        "done {} {steps} {accepted} {}",
        range.end,
        t1.elapsed().as_secs_f64()
    );
    let _ = out.flush();
    ExitCode::SUCCESS
}

/// Findings and figures of one interface.
#[derive(Debug, Default, Clone)]
struct Report {
    cases: u64,
    steps: u64,
    /// Inputs accepted rather than refused (per interface: `docs/reliability.md`).
    accepted: u64,
    /// Time spent in the cases, summed over the interface's workers (s).
    case_time_s: f64,
    /// Wall time of the interface including worker start-up and fixtures (s).
    wall_s: f64,
    panics: BTreeMap<u64, String>,
    violations: BTreeMap<u64, String>,
    /// Aborts (allocation failure, stack overflow, signal) and hangs.
    fatal: BTreeMap<u64, String>,
    incomplete: Option<String>,
}

impl Report {
    fn findings(&self) -> usize {
        self.panics.len() + self.violations.len() + self.fatal.len()
    }
}

/// What one worker process reported.
struct WorkerRun {
    done: bool,
    /// Cases completed, steps, accepted inputs and case time (at the end, or up to the case
    /// that killed it).
    cases_to: u64,
    steps: u64,
    accepted: u64,
    time_s: f64,
    /// The case it was running when it died.
    running: Option<u64>,
    stderr: String,
    status: String,
}

fn spawn_worker(
    exe: &std::path::Path,
    interface: Interface,
    from: u64,
    args: &Args,
    report: &mut Report,
) -> Result<WorkerRun, String> {
    let progress = std::env::temp_dir().join(format!(
        "fuzz-accept-{}-{}.case",
        std::process::id(),
        interface.name()
    ));
    let mut cmd = Command::new(exe);
    cmd.args([
        "worker",
        "--interface",
        interface.name(),
        "--from",
        &from.to_string(),
        "--to",
        &args.cases.to_string(),
        "--seed",
        &args.seed.to_string(),
        "--case-timeout-s",
        &args.case_timeout_s.to_string(),
        "--memory-cap-mib",
        &args.memory_cap_mib.to_string(),
        "--progress-file",
    ]);
    cmd.arg(&progress);
    let started = Instant::now();
    let mut setup_s = 0.0;
    let mut child = cmd
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .map_err(|e| format!("cannot start worker: {e}"))?;
    let mut err = child.stderr.take().ok_or("no stderr")?;
    let err_thread = std::thread::spawn(move || {
        let mut s = String::new();
        let _ = err.read_to_string(&mut s);
        s
    });
    let stdout = child.stdout.take().ok_or("no stdout")?;
    let mut run = WorkerRun {
        done: false,
        cases_to: from,
        steps: 0,
        accepted: 0,
        time_s: 0.0,
        running: None,
        stderr: String::new(),
        status: String::new(),
    };
    for line in BufReader::new(stdout).lines() {
        let Ok(line) = line else { break };
        let mut it = line.splitn(3, ' ');
        let (tag, a, rest) = (
            it.next().unwrap_or(""),
            it.next().unwrap_or(""),
            it.next().unwrap_or(""),
        );
        let n: u64 = a.parse().unwrap_or(0);
        match tag {
            "panic" => {
                report.panics.insert(n, rest.to_string());
            }
            "violation" => {
                report.violations.insert(n, rest.to_string());
            }
            "ckpt" | "done" => {
                let f: Vec<&str> = rest.split(' ').collect();
                run.cases_to = n;
                run.steps = f.first().and_then(|x| x.parse().ok()).unwrap_or(0);
                run.accepted = f.get(1).and_then(|x| x.parse().ok()).unwrap_or(0);
                run.time_s = f.get(2).and_then(|x| x.parse().ok()).unwrap_or(0.0);
                run.done = tag == "done";
            }
            "setup" => setup_s = rest.parse().unwrap_or(0.0),
            _ => {}
        }
    }
    let status = child.wait().map_err(|e| format!("worker: {e}"))?;
    run.stderr = err_thread.join().unwrap_or_default();
    run.status = format!("{status}");
    run.done &= status.success();
    if !run.done
        && let Ok(b) = std::fs::read(&progress)
        && let Some(record) = b.get(..24)
    {
        let word = |i: usize| {
            let mut w = [0u8; 8];
            w.copy_from_slice(&record[8 * i..8 * i + 8]);
            u64::from_le_bytes(w)
        };
        run.running = Some(word(0));
        run.cases_to = word(0);
        run.steps = word(1);
        run.accepted = word(2);
        run.time_s = (started.elapsed().as_secs_f64() - setup_s).max(0.0);
    }
    let _ = std::fs::remove_file(&progress);
    Ok(run)
}

/// Why a worker died, from its stderr.
fn cause(stderr: &str, status: &str, cap_mib: u64) -> String {
    if let Some(hang) = stderr.lines().find_map(|l| l.strip_prefix("fatal ")) {
        return hang.split_once(' ').map_or(hang, |(_, m)| m).to_string();
    }
    if let Some(line) = stderr.lines().find(|l| l.contains("memory allocation of")) {
        format!(
            "abort: {} (address space capped at {cap_mib} MiB)",
            line.trim()
        )
    } else if stderr.contains("overflowed its stack") {
        "abort: stack overflow".to_string()
    } else {
        let tail: Vec<&str> = stderr.lines().rev().take(3).collect();
        format!("abort: worker {status}: {}", one_line(&tail.join(" | ")))
    }
}

fn drive(exe: &std::path::Path, interface: Interface, args: &Args) -> Report {
    let t0 = Instant::now();
    let mut report = Report::default();
    let mut from = 0u64;
    while from < args.cases {
        let run = match spawn_worker(exe, interface, from, args, &mut report) {
            Ok(r) => r,
            Err(e) => {
                report.incomplete = Some(e);
                break;
            }
        };
        report.steps += run.steps;
        report.accepted += run.accepted;
        report.case_time_s += run.time_s;
        if run.done {
            from = args.cases;
            break;
        }
        if run.stderr.starts_with("fixture:") {
            report.incomplete = Some(one_line(run.stderr.trim()));
            break;
        }
        let Some(culprit) = run.running.filter(|n| *n >= from) else {
            report.incomplete = Some(format!(
                "a worker died before its first case: {}",
                cause(&run.stderr, &run.status, args.memory_cap_mib)
            ));
            break;
        };
        report.fatal.insert(
            culprit,
            cause(&run.stderr, &run.status, args.memory_cap_mib),
        );
        from = culprit + 1;
        if report.fatal.len() >= MAX_FATAL_PER_INTERFACE {
            report.incomplete = Some(format!(
                "stopped after {MAX_FATAL_PER_INTERFACE} aborts/hangs, at case {from}"
            ));
            break;
        }
    }
    report.cases = from;
    report.wall_s = t0.elapsed().as_secs_f64();
    report
}

/// A finding's message with its numbers blanked, to group findings of one kind.
fn shape(msg: &str) -> String {
    let mut out = String::with_capacity(msg.len());
    let mut in_number = false;
    for c in msg.chars() {
        if c.is_ascii_digit() {
            if !in_number {
                out.push('#');
            }
            in_number = true;
        } else {
            in_number = false;
            out.push(c);
        }
    }
    out
}

fn print_findings(interface: Interface, r: &Report, seed: u64) {
    let show = |kind: &str, m: &BTreeMap<u64, String>| {
        let mut groups: BTreeMap<String, Vec<u64>> = BTreeMap::new();
        for (n, msg) in m {
            groups.entry(shape(msg)).or_default().push(*n);
        }
        for cases in groups.values() {
            let first = cases[0];
            let examples: Vec<String> = cases.iter().take(5).map(u64::to_string).collect();
            println!(
                "  {kind} x{} (cases {}{}): {}",
                cases.len(),
                examples.join(", "),
                if cases.len() > 5 { ", ..." } else { "" },
                m[&first]
            );
            println!(
                "    reproduce: cargo run --release -p fuzz-accept -- --seed {seed} --only {} --case {first}",
                interface.name()
            );
        }
    };
    show("panic", &r.panics);
    show("violation", &r.violations);
    show("abort/hang", &r.fatal);
    if let Some(why) = &r.incomplete {
        println!("  INCOMPLETE: {why}");
    }
}

fn json_report(args: &Args, results: &[(Interface, Report)]) -> serde_json::Value {
    let list = |m: &BTreeMap<u64, String>| {
        serde_json::Value::Array(
            m.iter()
                .map(|(n, s)| serde_json::json!({ "case": n, "message": s }))
                .collect(),
        )
    };
    serde_json::json!({
        "seed": args.seed,
        "cases_requested": args.cases,
        "interfaces": results.iter().map(|(i, r)| serde_json::json!({
            "interface": i.name(),
            "target": i.target(),
            "cases": r.cases,
            "controller_steps": r.steps,
            "accepted": r.accepted,
            "panics": list(&r.panics),
            "violations": list(&r.violations),
            "aborts_and_hangs": list(&r.fatal),
            "case_time_s": r.case_time_s,
            "wall_time_s": r.wall_s,
            "incomplete": r.incomplete,
        })).collect::<Vec<_>>(),
    })
}

fn single_case(interface: Interface, seed: u64, n: u64) -> ExitCode {
    install_panic_recorder();
    let ctx = Context::new();
    if let Err(e) = ctx.prepare(interface) {
        eprintln!("{e}");
        return ExitCode::from(2);
    }
    let outcome = run_case(&ctx, seed, interface, n, Show(true));
    println!("outcome: {outcome:?}");
    match outcome {
        Outcome::Pass(_) => ExitCode::SUCCESS,
        _ => ExitCode::from(1),
    }
}

fn main() -> ExitCode {
    let args = Args::parse();
    if let Some(Worker::Worker {
        interface,
        from,
        to,
        seed,
        case_timeout_s,
        memory_cap_mib,
        progress_file,
    }) = &args.worker
    {
        cap_address_space(memory_cap_mib << 20);
        return worker(
            *interface,
            *from..*to,
            *seed,
            *case_timeout_s,
            progress_file,
        );
    }
    if !(args.case_timeout_s.is_finite() && args.case_timeout_s > 0.0) {
        eprintln!("error: --case-timeout-s must be a positive number of seconds");
        return ExitCode::from(2);
    }
    let mut interfaces = if args.only.is_empty() {
        Interface::ALL.to_vec()
    } else {
        args.only.clone()
    };
    interfaces.sort();
    interfaces.dedup();
    if let Some(n) = args.case {
        if interfaces.len() != 1 {
            eprintln!("error: --case needs exactly one --only interface");
            return ExitCode::from(2);
        }
        cap_address_space(args.memory_cap_mib << 20);
        return single_case(interfaces[0], args.seed, n);
    }
    let exe = match std::env::current_exe() {
        Ok(e) => e,
        Err(e) => {
            eprintln!("error: cannot find own executable: {e}");
            return ExitCode::from(2);
        }
    };
    let jobs = args
        .jobs
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()))
        .max(1);
    println!(
        "fuzz-accept: {} cases per interface, seed {}, {} interface(s), {jobs} at a time",
        args.cases,
        args.seed,
        interfaces.len()
    );
    let t0 = Instant::now();
    // The slowest interfaces first, so that the others fill the remaining workers.
    let mut order = interfaces.clone();
    order.sort_by_key(|i| !matches!(i, Interface::Vehicle | Interface::Campaign));
    let queue = Arc::new(Mutex::new(std::collections::VecDeque::from(order)));
    let results = Arc::new(Mutex::new(Vec::new()));
    let args = Arc::new(args);
    let mut threads = Vec::new();
    for _ in 0..jobs.min(interfaces.len()) {
        let (queue, results, args, exe) =
            (queue.clone(), results.clone(), args.clone(), exe.clone());
        threads.push(std::thread::spawn(move || {
            let next = || queue.lock().ok().and_then(|mut q| q.pop_front());
            while let Some(i) = next() {
                let r = drive(&exe, i, &args);
                println!(
                    "{:<10} {:>9} cases  {} panics  {} violations  {} aborts/hangs  {:.1} s{}",
                    i.name(),
                    r.cases,
                    r.panics.len(),
                    r.violations.len(),
                    r.fatal.len(),
                    r.case_time_s,
                    if r.incomplete.is_some() {
                        "  INCOMPLETE"
                    } else {
                        ""
                    }
                );
                if let Ok(mut res) = results.lock() {
                    res.push((i, r));
                }
            }
        }));
    }
    for t in threads {
        let _ = t.join();
    }
    let mut results = results.lock().map(|r| r.clone()).unwrap_or_default();
    results.sort_by_key(|(i, _)| *i);
    println!();
    println!(
        "| interface | cases | panics | violations | aborts/hangs | accepted | controller steps | time (s) | cases/s |"
    );
    println!("|---|---:|---:|---:|---:|---:|---:|---:|---:|");
    let mut failed = false;
    for (i, r) in &results {
        failed |= r.findings() > 0 || r.incomplete.is_some();
        println!(
            "| {} | {} | {} | {} | {} | {} | {} | {:.1} | {:.0} |",
            i.name(),
            r.cases,
            r.panics.len(),
            r.violations.len(),
            r.fatal.len(),
            r.accepted,
            r.steps,
            r.case_time_s,
            r.cases as f64 / r.case_time_s.max(1e-9)
        );
    }
    println!("total wall time {:.1} s", t0.elapsed().as_secs_f64());
    for (i, r) in &results {
        if r.findings() > 0 || r.incomplete.is_some() {
            println!("{}:", i.name());
            print_findings(*i, r, args.seed);
        }
    }
    if let Some(path) = &args.json {
        let text = serde_json::to_string_pretty(&json_report(&args, &results)).unwrap_or_default();
        if let Err(e) = std::fs::write(path, text) {
            eprintln!("error: cannot write {}: {e}", path.display());
            return ExitCode::from(2);
        }
    }
    if failed {
        println!("FAIL");
        ExitCode::from(1)
    } else {
        println!("PASS: no panic, no violation, no abort or hang");
        ExitCode::SUCCESS
    }
}
