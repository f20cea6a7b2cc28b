#!/usr/bin/env bash
# Benchmark of the drive runtime on this machine (not CI): the runtime at 10 kHz on the real
# clock with SCHED_FIFO where permitted, and Debian's cyclictest (rt-tests, installed here if
# missing) at the same period, priority and CPU, so that the runtime's wake-up latency can be
# read against what the OS gives any thread.
#
# The two take turns in ROUNDS short rounds on the same CPU (runtime, cyclictest, runtime,
# ...) and each side's rounds are pooled: on a shared machine the load changes within a
# minute, and two back-to-back minutes compare the load as much as the programs. Both
# distributions are binned alike (1 us, cyclictest's histogram), so their percentiles are
# read the same way.
#
#   scripts/bench-runtime.sh [SECONDS] [PRIORITY] [CPU] [ROUNDS]
#
# SECONDS per side (default 60), PRIORITY (80), CPU for both (default the last one: CPU 0
# usually serves the most interrupts), ROUNDS (6). The helper threads of the runtime (logger,
# host) stay off that CPU. Files in out/bench-runtime/: per round the runtime's CSV and
# statistics and cyclictest's histogram, and summary.txt.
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

echo "== $rounds rounds of ${round_s} s each: dualv-drive, then cyclictest, on CPU $cpu," \
    "${period_us} us, SCHED_FIFO $priority"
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
    ./target/release/dualv-drive run --clock real --config "$out/drive.toml" \
        --program "$out/program.toml" > "$out/runtime-$r.txt"
    # As many loops as the runtime ran cycles, so that both sides weigh the same.
    cycles=$(( $(wc -l < "$out/run-$r.csv") - 2 ))
    cyclictest -m -q -t 1 -p "$priority" -i "$period_us" -l "$cycles" \
        -h 2000 -a "$cpu" > "$out/cyclictest-$r.txt"
    echo "   round $r: $(grep -m1 'wake-up latency' "$out/runtime-$r.txt")"
done
grep -h '^real-time' "$out/runtime-1.txt"

# Percentiles of bins given as "bin count" lines on stdin; bin b holds [b, b + 1) x WIDTH us.
percentiles() {
    awk -v name="$1" -v width="${2:-1}" '
        { n[$1] += $2; total += $2; if ($2 > 0 && $1 > max) max = $1 }
        END {
            split("0.5 0.99 0.999", q, " ")
            line = sprintf("%-34s", name ":")
            for (i = 1; i <= 3; i++) {
                need = q[i] * total; seen = 0
                for (b = 0; b <= max; b++) { seen += n[b]; if (seen >= need) break }
                line = line sprintf(" p%s %6g us,", q[i] * 100, b * width)
            }
            printf "%s max %g us (%d samples)\n", line, max * width, total
        }'
}
# A column of the runtime's CSVs in bins of WIDTH_NS (the first cycle, before the loop, left
# out).
runtime_bins() {
    for f in "$out"/run-*.csv; do
        awk -F, -v col="$1" -v width="$2" '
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
    # The cycle's own work in 0.1 us bins: its goal (2 us) is finer than cyclictest's bins.
    runtime_bins execution_ns 100 | percentiles "dualv-drive execution time" 0.1
    runtime_bins io_ns 100 | percentiles "dualv-drive backend I/O (sim)" 0.1
    echo "overruns: $(cat "$out"/runtime-stats-*.json | grep -o '"overruns": *[0-9]*' |
        awk -F: '{ s += $2 } END { print s }') (runtime), cyclictest loops woken 100 us or more" \
        "late: $(cat "$out"/cyclictest-*.txt | awk '/^[0-9]/ && $1 + 0 >= 100 { s += $2 } END { print s + 0 }')"
} | tee "$out/summary.txt"
echo "== files in $out"
