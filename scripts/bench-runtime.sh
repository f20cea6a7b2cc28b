#!/usr/bin/env bash
# Benchmark of the drive runtime on this machine (not CI): the runtime at 10 kHz on the real
# clock with SCHED_FIFO where permitted, and two references at the same period, priority and
# CPU: Debian's cyclictest (rt-tests, installed here if missing) for the wake-up latency,
# and `dualv-drive baseline` (the same cycle running a fixed workload calibrated to the
# runtime's median execution time) for the execution time. What the baseline shows beyond
# its median is the machine's (preemption, the host taking the vCPU, interrupts); the
# runtime's tail beyond the baseline's is the code's.
#
# The three take turns in ROUNDS short rounds on the same CPU (runtime, baseline,
# cyclictest, runtime, ...) and each side's rounds are pooled: on a shared machine the load
# changes within a minute, and back-to-back minutes compare the load as much as the
# programs. The latencies are binned alike (1 us, cyclictest's histogram), the execution
# times in 0.1 us bins. The steal time of the CPU (/proc/stat, what the hypervisor ran
# elsewhere while this guest's vCPU wanted to run) is taken over each side of each round.
#
#   scripts/bench-runtime.sh [SECONDS] [PRIORITY] [CPU] [ROUNDS]
#
# SECONDS per side (default 60), PRIORITY (80), CPU for all (default the last one: CPU 0
# usually serves the most interrupts), ROUNDS (6). The helper threads of the runtime (logger,
# host) stay off that CPU. Files in out/bench-runtime/: per round the runtime's CSV and
# statistics, the baseline's CSV and report, cyclictest's histogram, steal.txt and
# summary.txt.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
seconds="${1:-60}"
priority="${2:-80}"
cpu="${3:-$(($(nproc) - 1))}"
rounds="${4:-6}"
period_us=100
out="$root/out/bench-runtime"
rm -rf "$out" && mkdir -p "$out"

if ! command -v cyclictest >/dev/null; then
    echo "== installing rt-tests (cyclictest)"
    sudo=()
    [ "$(id -u)" = 0 ] || sudo=(sudo)
    "${sudo[@]}" apt-get update -qq && "${sudo[@]}" apt-get install -y -qq rt-tests >/dev/null
fi

echo "== building dualv-drive (release)"
cargo build --quiet --release -p dualv-runtime --bin dualv-drive

# One round's program: the reference experiment (10.5 s, from home back to home) repeated to
# cover the round.
round_s=$(( (seconds + rounds - 1) / rounds ))
reference="core/trajectory/programs/reference.toml"
{
    echo 'name = "bench"'
    echo 'start = [0.0, 0.0, 0.0]'
    for _ in $(seq $(( (round_s * 10 + 104) / 105 ))); do
        sed -n '/^\[\[segment\]\]/,$p' "$reference"
    done
} > "$out/program.toml"

# Steal time of CPU $cpu so far [ticks of USER_HZ] (field 8 of its line in /proc/stat).
steal_ticks() {
    awk -v c="cpu$cpu" '$1 == c { print $9 }' /proc/stat
}
user_hz=$(getconf CLK_TCK)
# The median of a column of a CSV (quoted header, the first row left out as in the bins).
csv_median() {
    awk -F, -v col="$1" '
        NR == 1 { for (i = 1; i <= NF; i++) if ($i == "\"" col "\"") c = i; next }
        NR > 2 { print $c }' "$2" | sort -n | awk '{ v[NR] = $1 } END { print v[int(NR / 2) + 1] }'
}
# Runs "$@" and appends "NAME ROUND SECONDS STEAL_TICKS" to steal.txt.
with_steal() {
    local name="$1" round="$2" before after t0 t1
    shift 2
    before=$(steal_ticks)
    t0=$(date +%s.%N)
    "$@"
    t1=$(date +%s.%N)
    after=$(steal_ticks)
    echo "$name $round $(echo "$t1 - $t0" | bc) $((after - before))" >> "$out/steal.txt"
}

echo "== $rounds rounds of ${round_s} s each: dualv-drive, its fixed-work baseline, then" \
    "cyclictest, on CPU $cpu, ${period_us} us, SCHED_FIFO $priority"
for r in $(seq "$rounds"); do
    # The example config, with the watchdog relaxed so that the run lasts and every overrun
    # is counted rather than stopping the robot.
    sed -e "s/^priority = .*/priority = $priority/" \
        -e "s/^max_overruns = .*/max_overruns = 1000000000/" \
        -e "s/^hard_limit_us = .*/hard_limit_us = 1000000.0/" \
        -e "s|^csv = .*|csv = \"$out/run-$r.csv\"|" \
        -e "s|^stats = .*|stats = \"$out/runtime-stats-$r.json\"|" \
        -e "s|^# cpu = .*|cpu = $cpu|" \
        runtime/config/dual-v.toml > "$out/drive.toml"
    with_steal runtime "$r" ./target/release/dualv-drive run --clock real \
        --config "$out/drive.toml" --program "$out/program.toml" > "$out/runtime-$r.txt"
    # As many loops as the runtime ran cycles, so that all sides weigh the same.
    cycles=$(( $(wc -l < "$out/run-$r.csv") - 2 ))
    median=$(csv_median execution_ns "$out/run-$r.csv")
    with_steal baseline "$r" ./target/release/dualv-drive baseline --config "$out/drive.toml" \
        --median-ns "$median" --cycles "$((cycles + 1))" --csv "$out/baseline-$r.csv" \
        > "$out/baseline-$r.txt"
    with_steal cyclictest "$r" cyclictest -m -q -t 1 -p "$priority" -i "$period_us" \
        -l "$cycles" -h 2000 -a "$cpu" > "$out/cyclictest-$r.txt"
    echo "   round $r: runtime $(grep -m1 'execution time' "$out/runtime-$r.txt")"
    echo "            baseline $(grep -m1 'execution time' "$out/baseline-$r.txt")"
done
grep -h '^real-time' "$out/runtime-1.txt"

# Percentiles of bins given as "bin count" lines on stdin; bin b holds [b, b + 1) x WIDTH us.
percentiles() {
    awk -v name="$1" -v width="${2:-1}" '
        { n[$1] += $2; total += $2; if ($2 > 0 && $1 > max) max = $1 }
        END {
            split("0.5 0.99 0.999", q, " ")
            line = sprintf("%-40s", name ":")
            for (i = 1; i <= 3; i++) {
                need = q[i] * total; seen = 0
                for (b = 0; b <= max; b++) { seen += n[b]; if (seen >= need) break }
                line = line sprintf(" p%s %6g us,", q[i] * 100, b * width)
            }
            printf "%s max %g us (%d samples)\n", line, max * width, total
        }'
}
# A column of CSVs (default the runtime's) in bins of WIDTH_NS (the first cycle, before the
# loop, left out).
runtime_bins() {
    local col="$1" width="$2"
    shift 2
    [ $# -gt 0 ] || set -- "$out"/run-*.csv
    for f in "$@"; do
        awk -F, -v col="$col" -v width="$width" '
            NR == 1 { for (i = 1; i <= NF; i++) if ($i == "\"" col "\"") c = i; next }
            NR > 2 { print int($c / width) }' "$f"
    done | sort -n | uniq -c | awk '{ print $2, $1 }'
}
{
    runtime_bins latency_ns 1000 | percentiles "dualv-drive wake-up latency"
    # Its histogram ends at 2000 us: overflows count in a last bin at their largest value.
    cat "$out"/cyclictest-*.txt | awk '/^[0-9]/ { print $1 + 0, $2 }
        /# Histogram Overflows/ { over += $4 } /# Max Latencies/ { if ($4 + 0 > max) max = $4 + 0 }
        END { if (over > 0) print max, over + 0 }' |
        percentiles "cyclictest latency"
    # The cycle's own work in 0.1 us bins: its goal (2 us) is finer than cyclictest's bins;
    # next to it the fixed work of the same median in the same cycle: the machine's part.
    runtime_bins execution_ns 100 | percentiles "dualv-drive execution time" 0.1
    runtime_bins execution_ns 100 "$out"/baseline-*.csv |
        percentiles "fixed-work baseline execution time" 0.1
    runtime_bins io_ns 100 | percentiles "dualv-drive backend I/O (sim)" 0.1
    runtime_bins prepare_ns 100 | percentiles "dualv-drive next tick's preparation" 0.1
    echo "overruns: $(cat "$out"/runtime-stats-*.json | grep -o '"overruns": *[0-9]*' |
        awk -F: '{ s += $2 } END { print s }') (runtime), cyclictest loops woken 100 us or more" \
        "late: $(cat "$out"/cyclictest-*.txt | awk '/^[0-9]/ && $1 + 0 >= 100 { s += $2 } END { print s + 0 }')"
    # Per round: both execution times side by side, and the CPU's steal time during each.
    echo "per round (execution p50 / p99.9 in us; steal of CPU $cpu in ms and % of the side's time):"
    for r in $(seq "$rounds"); do
        ex() { runtime_bins execution_ns 100 "$1" | percentiles x 0.1 |
            awk '{ print $3 " / " $9 }'; }
        st() { awk -v n="$1" -v r="$r" -v hz="$user_hz" '$1 == n && $2 == r {
            printf "%g ms (%.2f %%)", $4 * 1000 / hz, $4 * 100 / hz / $3 }' "$out/steal.txt"; }
        echo "  round $r: runtime $(ex "$out/run-$r.csv"), steal $(st runtime);" \
            "baseline $(ex "$out/baseline-$r.csv"), steal $(st baseline)"
    done
    awk -v hz="$user_hz" '{ t[$1] += $3; s[$1] += $4 } END { for (n in t)
        printf "steal of the CPU during %s: %g ms in %g s (%.3f %%)\n", n, s[n] * 1000 / hz,
            t[n], s[n] * 100 / hz / t[n] }' "$out/steal.txt" | sort
} | tee "$out/summary.txt"
echo "== files in $out"
