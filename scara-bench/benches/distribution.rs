//! The step-time distribution: every coupled step of the paper's loop through the packaged
//! FMUs' C ABI (`abi/coupled/step`: get θ, set θ, get τ, set τ, 2 × `fmi2DoStep`, h = 1 ms)
//! timed on its own, on one thread pinned to one CPU, beside the plain loop of the same
//! arithmetic (`scara_bench::plain`) timed the same way in the same run. `cargo xtask bench`
//! runs it and writes the "Step-time distribution" section of `docs/performance.md`.
//!
//! Each step is bracketed by two reads of the monotonic clock (`Instant::now`, Linux's
//! `CLOCK_MONOTONIC` through the vDSO); the difference, in nanoseconds, goes into an HDR
//! histogram (`hdrhistogram`, 3 significant digits, 1 ns to 60 s, allocated and pre-faulted
//! before the clock starts). The difference contains one clock read's own latency: it is
//! measured here (the difference of two back-to-back reads, and the mean cost of a read) and
//! reported beside the step times, never subtracted from them.
//!
//! Two scenarios, each for both loops, one after the other:
//! - `long`: one run of `long_steps` steps (10⁷ = 10⁴ s of simulated time in a full run:
//!   the step at 0.1 s, then settling and decaying states for hours of simulated time), its
//!   first step included; the histogram of each tenth of the run too, so that a cost that
//!   grows with the simulated time (subnormal numbers in decaying states) shows;
//! - `runs`: `runs` paper runs of 1 s (10⁴ in a full run, 10⁷ steps), each after `fmi2Reset`
//!   and a new initialization (not timed), every first step included and also recorded in a
//!   histogram of its own (`runs/*_first`): the one-time work a run does at its first step.
//!
//! No number is asserted (shared machines). Written to `$SCARA_BENCH_OUT/distribution.tsv`:
//! per series `S` (`long/coupled`, `long/plain`, `runs/coupled`, `runs/coupled_first`,
//! `runs/plain`, `runs/plain_first`) `S/count`, `S/p50`, `S/p99`, `S/p99.9`, `S/p99.99`,
//! `S/max`, `S/mean` (ns) and `S/over_10us` (samples above 10 µs); per long series
//! `S/window/<i>/{p50,p99.99,max}`; the thread's involuntary and voluntary context switches
//! and minor page faults over each scenario (`getrusage(RUSAGE_THREAD)`); the clock's
//! `timer/read` (mean ns per read), `timer/p50`, `timer/max`; the CPU the thread ran on, the
//! clock source and the load average before and after.
//!
//! `SCARA_BENCH_QUICK=1` (`cargo xtask bench --quick`) or `--quick`: 10⁵ steps and 100 runs.
//! `SCARA_BENCH_CPU=<n>` picks the CPU (default: the last one the process may run on).
//! Under `cargo test` (no `--bench`) a few thousand steps check that it runs.

use std::hint::black_box;
use std::time::Instant;

use hdrhistogram::Histogram;
use scara_bench::plain::Plain;
use scara_bench::report::{bench_mode, record};
use scara_bench::{Coupled, Fmus, STEPS_PER_RUN};

/// The output file in `$SCARA_BENCH_OUT`.
const TSV: &str = "distribution.tsv";

/// The windows a long run's histogram is also split into (each a tenth of the run).
const WINDOWS: usize = 10;

/// A sample above this (ns) is counted apart: far beyond any step's work, it is time the
/// thread did not run (an interrupt, the hypervisor, another task).
const FAR_NS: u64 = 10_000;

/// How much to measure.
#[derive(Debug, Clone, Copy)]
struct Plan {
    /// Steps of the long run.
    long_steps: usize,
    /// 1-s runs of the `runs` scenario.
    runs: usize,
    /// Back-to-back clock reads for the timer's own cost.
    timer_reads: usize,
}

impl Plan {
    fn of_args() -> Plan {
        let quick = std::env::var_os("SCARA_BENCH_QUICK").is_some_and(|v| v == "1")
            || std::env::args().any(|a| a == "--quick");
        if !bench_mode() {
            Plan {
                long_steps: 3_000,
                runs: 3,
                timer_reads: 1_000,
            }
        } else if quick {
            Plan {
                long_steps: 100_000,
                runs: 100,
                timer_reads: 100_000,
            }
        } else {
            Plan {
                long_steps: 10_000_000,
                runs: 10_000,
                timer_reads: 1_000_000,
            }
        }
    }
}

/// An empty histogram of nanoseconds (1 ns to 60 s, 3 significant digits), its counts
/// written once so that recording touches no new page.
fn histogram() -> Histogram<u64> {
    let mut h =
        Histogram::<u64>::new_with_bounds(1, 60_000_000_000, 3).expect("valid histogram bounds");
    h.reset();
    h
}

/// The nanoseconds from `start` to now.
#[inline(always)]
fn since(start: Instant) -> u64 {
    u64::try_from(start.elapsed().as_nanos()).unwrap_or(u64::MAX)
}

/// One series: the histogram and the samples above [`FAR_NS`].
#[derive(Debug)]
struct Series {
    h: Histogram<u64>,
    far: u64,
}

impl Series {
    fn new() -> Series {
        Series {
            h: histogram(),
            far: 0,
        }
    }

    #[inline(always)]
    fn add(&mut self, ns: u64) {
        self.h.saturating_record(ns);
        self.far += u64::from(ns > FAR_NS);
    }

    /// Writes `key/count`, the percentiles, `max`, `mean` and `over_10us` to the TSV and
    /// prints a line.
    fn record(&self, key: &str) {
        record(TSV, &format!("{key}/count"), self.h.len());
        for (name, q) in [
            ("p50", 0.5),
            ("p99", 0.99),
            ("p99.9", 0.999),
            ("p99.99", 0.9999),
        ] {
            record(TSV, &format!("{key}/{name}"), self.h.value_at_quantile(q));
        }
        record(TSV, &format!("{key}/max"), self.h.max());
        record(TSV, &format!("{key}/mean"), format!("{:.1}", self.h.mean()));
        record(TSV, &format!("{key}/over_10us"), self.far);
        println!(
            "{key:<20} {:>9} steps: p50 {:>6} ns, p99 {:>6} ns, p99.9 {:>6} ns, p99.99 {:>7} \
             ns, max {:>8} ns, mean {:>7.1} ns, {} above 10 µs",
            self.h.len(),
            self.h.value_at_quantile(0.5),
            self.h.value_at_quantile(0.99),
            self.h.value_at_quantile(0.999),
            self.h.value_at_quantile(0.9999),
            self.h.max(),
            self.h.mean(),
            self.far
        );
    }
}

/// The thread's counters of `getrusage(RUSAGE_THREAD)`: involuntary and voluntary context
/// switches, minor page faults.
#[derive(Debug, Clone, Copy, Default)]
struct Usage {
    involuntary: i64,
    voluntary: i64,
    minor_faults: i64,
}

impl Usage {
    fn now() -> Usage {
        let mut u = std::mem::MaybeUninit::<libc::rusage>::zeroed();
        // SAFETY: `u` is a valid, writable `rusage`; getrusage only writes it.
        #[allow(unsafe_code)]
        let (rc, u) = unsafe {
            let rc = libc::getrusage(libc::RUSAGE_THREAD, u.as_mut_ptr());
            (rc, u.assume_init())
        };
        if rc != 0 {
            return Usage::default();
        }
        Usage {
            involuntary: u.ru_nivcsw,
            voluntary: u.ru_nvcsw,
            minor_faults: u.ru_minflt,
        }
    }

    /// Writes the counts since `before` as `key/{involuntary,voluntary,minor_faults}`.
    fn record_since(before: Usage, key: &str) {
        let now = Usage::now();
        for (name, v) in [
            ("involuntary", now.involuntary - before.involuntary),
            ("voluntary", now.voluntary - before.voluntary),
            ("minor_faults", now.minor_faults - before.minor_faults),
        ] {
            record(TSV, &format!("{key}/{name}"), v);
        }
        println!(
            "{key}: {} involuntary and {} voluntary context switches, {} minor page faults",
            now.involuntary - before.involuntary,
            now.voluntary - before.voluntary,
            now.minor_faults - before.minor_faults
        );
    }
}

/// Pins the calling thread to one CPU (`sched_setaffinity`): `$SCARA_BENCH_CPU`, else the
/// highest-numbered CPU of the process's affinity mask (CPU 0 takes more of the machine's
/// interrupts on a typical Linux). Returns the CPU, or why it could not pin.
fn pin() -> Result<usize, String> {
    // SAFETY: `set` is a valid `cpu_set_t` for both calls, of the size passed; the CPU_*
    // helpers index within it (CPU_SET and CPU_ISSET check the index against its size).
    #[allow(unsafe_code)]
    unsafe {
        let mut set: libc::cpu_set_t = std::mem::zeroed();
        let size = std::mem::size_of::<libc::cpu_set_t>();
        if libc::sched_getaffinity(0, size, &mut set) != 0 {
            return Err(format!(
                "sched_getaffinity: {}",
                std::io::Error::last_os_error()
            ));
        }
        let allowed: Vec<usize> = (0..libc::CPU_SETSIZE as usize)
            .filter(|&c| libc::CPU_ISSET(c, &set))
            .collect();
        let cpu = match std::env::var("SCARA_BENCH_CPU") {
            Ok(v) => v
                .parse::<usize>()
                .map_err(|e| format!("SCARA_BENCH_CPU={v}: {e}"))?,
            Err(_) => *allowed.last().ok_or("an empty affinity mask")?,
        };
        if !allowed.contains(&cpu) {
            return Err(format!("CPU {cpu} is not in the affinity mask {allowed:?}"));
        }
        libc::CPU_ZERO(&mut set);
        libc::CPU_SET(cpu, &mut set);
        if libc::sched_setaffinity(0, size, &set) != 0 {
            return Err(format!(
                "sched_setaffinity: {}",
                std::io::Error::last_os_error()
            ));
        }
        Ok(cpu)
    }
}

/// The 1-minute load average (`/proc/loadavg`).
fn load() -> String {
    std::fs::read_to_string("/proc/loadavg")
        .ok()
        .and_then(|t| t.split_whitespace().next().map(str::to_owned))
        .unwrap_or_else(|| "?".into())
}

/// The kernel's clock source (`/sys/devices/system/clocksource/clocksource0`).
fn clock_source() -> String {
    std::fs::read_to_string("/sys/devices/system/clocksource/clocksource0/current_clocksource")
        .map(|s| s.trim().to_owned())
        .unwrap_or_else(|_| "?".into())
}

/// The clock's own cost: the mean time of one `Instant::now` (over `n` reads in a row) and
/// the distribution of the difference of two back-to-back reads (what a sample adds to the
/// step it brackets, besides the step).
fn timer(n: usize) {
    let start = Instant::now();
    let mut last = start;
    for _ in 0..n {
        last = black_box(Instant::now());
    }
    let per_read = (last - start).as_nanos() as f64 / n as f64;
    let mut pairs = Series::new();
    for _ in 0..n {
        let t0 = Instant::now();
        pairs.add(since(t0));
    }
    record(TSV, "timer/read", format!("{per_read:.1}"));
    record(TSV, "timer/reads", n);
    record(TSV, "timer/p50", pairs.h.value_at_quantile(0.5));
    record(TSV, "timer/p99.99", pairs.h.value_at_quantile(0.9999));
    record(TSV, "timer/max", pairs.h.max());
    println!(
        "timer: {per_read:.1} ns per Instant::now ({n} reads); back-to-back pairs p50 {} ns, \
         p99.99 {} ns, max {} ns",
        pairs.h.value_at_quantile(0.5),
        pairs.h.value_at_quantile(0.9999),
        pairs.h.max()
    );
}

/// A loop both scenarios time: the coupled FMUs or the plain loop.
trait Loop {
    /// One communication step.
    fn step(&mut self);
    /// Back to `t = 0`, ready for a first step (not timed).
    fn restart(&mut self);
    /// `θ1` now (rad), so that nothing is optimized away.
    fn theta1(&mut self) -> f64;
}

impl Loop for Coupled {
    #[inline(always)]
    fn step(&mut self) {
        Coupled::step(self).expect("coupled step");
    }
    fn restart(&mut self) {
        Coupled::restart(self).expect("restart");
    }
    fn theta1(&mut self) -> f64 {
        self.theta().expect("theta")[0]
    }
}

impl Loop for Plain {
    #[inline(always)]
    fn step(&mut self) {
        // Opaque to the optimizer between steps, as the coupled loop's state is.
        black_box(&mut *self).step();
    }
    fn restart(&mut self) {
        Plain::restart(self);
    }
    fn theta1(&mut self) -> f64 {
        self.theta()[0]
    }
}

/// One run of `steps` steps from a fresh start (`restart` first, not timed), each step timed
/// into `all` and into the window of its tenth of the run.
fn long(l: &mut impl Loop, steps: usize, key: &str) {
    let mut all = Series::new();
    let mut windows: Vec<Series> = (0..WINDOWS).map(|_| Series::new()).collect();
    l.restart();
    let usage = Usage::now();
    let mut first = 0;
    for k in 0..steps {
        let t0 = Instant::now();
        l.step();
        let ns = since(t0);
        if k == 0 {
            first = ns;
        }
        all.add(ns);
        windows[k * WINDOWS / steps].add(ns);
    }
    Usage::record_since(usage, key);
    black_box(l.theta1());
    all.record(key);
    record(TSV, &format!("{key}/first"), first);
    for (i, w) in windows.iter().enumerate() {
        for (name, v) in [
            ("p50", w.h.value_at_quantile(0.5)),
            ("p99.99", w.h.value_at_quantile(0.9999)),
            ("max", w.h.max()),
        ] {
            record(TSV, &format!("{key}/window/{i}/{name}"), v);
        }
    }
    let medians: Vec<String> = windows
        .iter()
        .map(|w| w.h.value_at_quantile(0.5).to_string())
        .collect();
    println!(
        "{key}: first step {first} ns; p50 per tenth of the run (ns): {}",
        medians.join(" ")
    );
}

/// `runs` runs of [`STEPS_PER_RUN`] steps, each after `restart` (not timed): every step into
/// `key`, the first of each run also into `key_first`.
fn runs(l: &mut impl Loop, runs: usize, key: &str) {
    let mut all = Series::new();
    let mut first = Series::new();
    let usage = Usage::now();
    let mut sum = 0.0;
    for _ in 0..runs {
        l.restart();
        for k in 0..STEPS_PER_RUN {
            let t0 = Instant::now();
            l.step();
            let ns = since(t0);
            all.add(ns);
            if k == 0 {
                first.add(ns);
            }
        }
        sum += l.theta1();
    }
    Usage::record_since(usage, key);
    black_box(sum);
    all.record(key);
    first.record(&format!("{key}_first"));
}

fn main() {
    let plan = Plan::of_args();
    let fmus = Fmus::load().expect("packaged FMUs (cargo xtask fmu)");
    let cpu = pin();
    match &cpu {
        Ok(c) => {
            record(TSV, "cpu", c);
            println!("pinned to CPU {c}");
        }
        Err(e) => {
            record(TSV, "cpu", "not pinned");
            eprintln!("not pinned: {e}");
        }
    }
    record(TSV, "clock_source", clock_source());
    record(TSV, "load_before", load());
    record(TSV, "long_steps", plan.long_steps);
    record(TSV, "runs", plan.runs);
    record(TSV, "steps_per_run", STEPS_PER_RUN);

    let mut coupled = Coupled::new(&fmus).expect("coupled FMUs");
    let mut plain = Plain::new().expect("plain loop");
    // Warm-up: code, data and branch predictors of both loops, one paper run each.
    for l in [&mut coupled as &mut dyn Loop, &mut plain] {
        l.restart();
        for _ in 0..STEPS_PER_RUN {
            l.step();
        }
    }

    timer(plan.timer_reads);
    long(&mut coupled, plan.long_steps, "long/coupled");
    long(&mut plain, plan.long_steps, "long/plain");
    runs(&mut coupled, plan.runs, "runs/coupled");
    runs(&mut plain, plan.runs, "runs/plain");
    record(TSV, "load_after", load());
}
