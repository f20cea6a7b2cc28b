#!/usr/bin/env bash
# Mutation testing (issue 15): installs cargo-mutants into the user's cargo and runs it over
# core/, fmu/glue, fmu/controller, fmu/plant and harness. Not part of CI: a full run takes
# hours on 2 cores. The configuration, with the reason for every exclusion, is mutants.toml;
# the figures of the runs done so far and the survivors' notes are in the README section
# "Mutation testing".
#
# Usage:
#   scripts/mutants.sh                 every group below, one after the other
#   scripts/mutants.sh model           one group: model, trajectory, control, fmu or harness
#   scripts/mutants.sh model FILE...   one group, only mutants in these files (globs)
# Environment: MUTANTS_JOBS (default 1), MUTANTS_OUT (default target/mutants), MUTANTS_ARGS
# (more cargo-mutants options, e.g. --re 'check_torque' to re-run chosen mutants, or
# --timeout-multiplier 3), MUTANTS_IN_PLACE=1 (mutate this tree's files and build in its
# target/ instead of a scratch copy: no second dependency build, but run it in a worktree
# of its own, e.g. `git worktree add --detach ../mutants-run`, as the sources change under
# it; cargo-mutants then runs one mutant at a time and MUTANTS_JOBS is not used).
# Each group's results land in $MUTANTS_OUT/<group>/mutants.out (caught.txt, missed.txt,
# timeout.txt, unviable.txt, outcomes.json). The script exits non-zero if any mutant is
# missed or times out.
# A run stopped part-way (a whole group takes 30 min to 3 h) continues with the same
# MUTANTS_OUT and MUTANTS_ARGS=--iterate, on the same commit: cargo-mutants then skips what
# the earlier pieces caught or found unviable (previously_caught.txt lists both together,
# mutants.out.old holds the last piece) and tests the rest, the missed ones again: keep
# each piece's summary line for the figures. Stop a piece with Ctrl-C, which puts the
# mutated file back.
#
# Notes on survivors: each missed mutant is either killed by a test (named in the README
# section) or listed here as equivalent to the original, with the reason.
# - core/control/src/projection.rs, saturate_uniformly: `peak > limit` -> `peak >= limit`.
#   At peak == limit the scale is limit / peak = 1 exactly, so tau *= 1.0 changes no bit
#   and 1.0 is returned either way.
# - core/control/src/velocity_filter.rs, advance_primed (`update` before the 12-24 night):
#   `v.abs() < RATE_FLOOR` -> `<=`. Differs only for |v| == 1e-200 exactly, which either way
#   is set to or left at a value that is zero for any purpose (the floor's point is to
#   avoid subnormals, 1e-200 is not one).
# - core/control/src/tracker.rs, Tracker::tick and Tracker::upcoming: the six mutants of the
#   guards `tick == self.next_tick` and `t == tick` (to true, to false, == to !=), and
#   upcoming()'s `!matches!(..)` with the `!` deleted (the full control run of the night). The
#   cached upcoming sample, when present, always belongs to the next tick (upcoming() stores
#   it under next_tick, tick() takes it before advancing, start() and restore() clear it,
#   undo_tick() stores the undone tick's sample under the index it steps back to),
#   and Program::sample is a pure function of t, so sampling again gives the same bits: the
#   guards only spare a second evaluation of the program, a cost, not a behaviour.
# - core/trajectory/src/feasibility.rs, state_is_constant -> false: it only lets assess()
#   evaluate a rest, or a move whose ends are equal, once instead of at every sample; the
#   samples of such a segment are all the same state, so the report is the same (the
#   shortcut's equality with plain sampling is what tests/feasibility_shortcuts.rs checks).
# - core/model/src/simulation.rs, substeps: `n < 1.0` -> `n <= 1.0`. n is a ceil, so the two
#   differ only at n == 1.0, where both branches return 1.
# - core/model/src/simulation.rs, substeps `1.0 - SUBSTEP_SLACK` -> `1.0 / SUBSTEP_SLACK`, and
#   integrate `max_step > 0.0` -> `>=` or `==`: not equivalent, but they time out rather
#   than fail (a million times the steps, or usize::MAX steps for a zero max_step): the tests
#   do not pass, and cargo-mutants reports a timeout.
# - core/model/src/params.rs, `Model::dual_v` -> Default::default(): `Default for Model` is
#   `dual_v()`, so the mutant calls itself forever; at opt-level 2 the tail call becomes a
#   loop, and the first test that builds a model hangs instead of overflowing its stack: a
#   timeout, not a pass.
# - harness/src/exchange.rs, `<impl Exchanged for f64>::get_stored` and `set_stored` -> None:
#   the batch then takes the buffered path, which moves the same bits (an unconverted Real
#   is passed as it is there too, `from_store`); the direct path saves the copy, a cost.
# - fmu/plant/src/plant.rs, the fast paths that fall back to the general one with the same
#   result: `plan_reals` -> 0 (every batch then takes the general `get_reals` and
#   `set_reals`), `get_reals`' guard `self.built` -> false (get_real builds first, then reads the
#   same output), `set_reals`' guard `value.is_finite()` -> false (set_real checks and
#   writes the same torque), and do_step's remembered sub-step count, guard
#   `n > 0 && (s, m) == key` -> false and `>` -> `==`, `<`, `>=` (the count is recomputed
#   by the same pure `substeps`; it is at least 1, and the initial (0, 0, 0) would match
#   only a zero step, which the glue refuses).
# - fmu/glue/src/batch.rs, `key`: `|` -> `^` joins bit fields that do not overlap (the
#   first reference above bit 32, the length in bits 8-15, the type below 8), so the word is
#   the same. `find`'s `vrs.len() > MAX_BATCH` -> `==` or `>=`, and `remember`'s -> `>=`: a
#   batch of exactly MAX_BATCH is then checked in full at every call instead of found (a
#   cost); a longer one is never remembered, and the key holds the length, so no entry
#   matches it either way.
# - fmu/glue/src/entry.rs, `check_array`: `b > isize::MAX` -> `>=` differs only for an array
#   of exactly isize::MAX bytes, which no address space holds (and which, for elements of 2
#   bytes or more, no count gives: the product is even, isize::MAX odd).
# - fmu/controller/src/outputs.rs, `TABLE_LEN` (the loops over BLOCKS, `+ 1`, `max`): the
#   largest output reference is a single (lambda), so the blocks' part cannot change the
#   length; a length too short for any reference fails the build (the const TABLE's index
#   is out of bounds), so no mutant there can make the table wrong unnoticed.
# - fmu/controller/src/outputs.rs, `Output::time_only` -> true: a batch with a torque or an
#   estimate then takes `pending_reals`, whose arm for such an output evaluates the tick
#   as the general path does (same values, same tick count). (-> false is killed: the
#   time-only reads before q would cost a tick, which the test counts.)
# - fmu/glue/src/instance.rs, the dense row index (`index_rows` -> vec![], its bounds
#   `max > MAX_INDEXED_VR || ...` mutated, `1 << 14` -> `>>`, `settable_mask`'s `n += 1` ->
#   `*=`): without the index, or with empty settable masks, every reference is looked up
#   in the table and every Set batch checked in full, with the same answers (a cost); so
#   too `settable_states` without its indexed arm and `check_gettable`'s indexed guard
#   `r.access == access` -> false (the table lookup gives the same mask and answer).
#   `refuse`'s fatal arm and its guard `self.state != FmuState::Fatal`: no error of the
#   glue has fmi2Fatal status (a model fails with an error or a discard), so the fatal state
#   is never entered; the arm is kept so that a fatal status, if one is ever added, latches
#   as the standard says.
# - harness/src/exchange.rs, `Gets`/`Sets`/`Exchange::is_empty` -> false (an empty group is
#   then run, and does nothing) and `Batch<T, Source>::set`'s `!self.all_known` -> `all_known`
#   (the batch is then set value by value, every value known: the same inputs, in more calls).
# - fmu/glue/src/parameter.rs, the `Value` accessors' defaults (`real`, `integer`, `boolean`,
#   `text` -> Some(..) for a parameter of another type): the glue refuses a reference of
#   another type before the model is asked, so they are not reached through the C ABI.
# - fmu/controller/src/controller.rs, the read fast paths that fall back to a general path
#   with the same bits: `plan_reals` -> 0, and its and `get_reals`' `time_only &=` -> `|=`
#   (a batch with a tick output is then taken for time-only: `pending_reals` and
#   `pending_samples` evaluate the tick for it, or give up to the path that does);
#   `evaluated` -> false and `tick_reals`' guard `evaluated` -> false (`current` returns
#   the evaluated tick without evaluating it again); `pending_samples` -> false, its match
#   arms deleted, and its `!r.evaluated` -> `r.evaluated` (it is only called when the tick
#   is not evaluated; `false` hands the batch to `pending_reals`, which reads the same
#   sample); `get_planned_reals`' `plan == plan::SAMPLE` -> `!=` and `!evaluated` ->
#   `evaluated` before `pending_samples` (it then gives up on any batch that is not the
#   reference sample's, or on an evaluated tick, and the next path reads the same bits).
# - fmu/controller/src/controller.rs, `get_boolean`'s guard `r == vr::FAULT` -> true: the
#   glue refuses every reference that is not a Boolean of the table before the model is
#   asked, and FAULT is the only Boolean that is not a parameter.
# - fmu/controller/src/controller.rs, do_step's `!self.evaluated()` -> `self.evaluated()`:
#   the tick due at the point is then run by the step's own loop with the same q, instead
#   of by `current()` first; the same ticks, values and count (a fault's warning may name
#   the tick's time instead of the communication point, the same instant).
# - fmu/controller/src/controller.rs, do_step's tick bound `end > first + MAX` -> `>=`: it
#   differs only for a step of exactly MAX_TICKS_PER_STEP (1e7) ticks, which a test would
#   have to run (about a minute). Killed since (12-25): the rule is
#   `limits::exceeds_tick_bound`, whose test
#   `issue_15_a_step_of_exactly_the_tick_bound_passes_and_one_more_tick_is_refused` passes
#   a cutoff of exactly first + MAX.
# - fmu/controller/src/controller.rs, do_step's tick loop `<` -> `<=`: `end` is the cutoff,
#   the tick periods minus TICK_TOLERANCE, so it is an integer (where the two differ) only
#   for a step ending exactly TICK_TOLERANCE periods after a tick, which no grid gives.
# - fmu/glue/src/model.rs, `Log::events_enabled` -> true: it only spares a model the
#   formatting of an event nobody reads; the logger drops a disabled category itself.
#   (-> false is killed by issue_15_a_model_event_is_logged_in_log_events.)
# - fmu/glue/src/model.rs, the default `Model::plan_reals` -> 1: the plan is the model's
#   own token, and the default get_planned_reals and set_planned_reals ignore it.
# - core/model/src/kinematics/mod.rs, `wrap_angle`: `angle > PI` with its `-` deleted turns
#   the in-range shortcut off, and `remainder` then returns every in-range angle exactly
#   (-pi included: it gives -pi, which the next line moves to +pi): the same values, one
#   division more.
# - harness/src/master.rs, the progress bar: `progress_bar` -> None and its `&&`, `>=`, and
#   in `simulate` the redraw interval (`steps / 200`, `completed % tick == 0`): they decide
#   whether and when a bar is drawn on the terminal, for people; no result depends on it.
# Found by the runs of 12-24 evening (forward.rs, inverse.rs, the harness's instance.rs):
# - core/model/src/kinematics/forward.rs, the working-mode check `transmission *
#   elbow.sign() > 0.0`: `*` -> `/` divides by +-1, the same bits; `>` -> `>=` differs only
#   for a transmission of exactly zero, which the serial-singularity check before it has
#   already refused.
# - core/model/src/kinematics/forward.rs and inverse.rs (`Data::update`), the
#   serial-singularity guards `< SERIAL_SINGULARITY` -> `<=`: differ only for a
#   transmission of exactly 1e-6, which no pose or encoder angles in a test give. Killed
#   since (12-25): both call `kinematics::check_transmission`, whose test
#   `issue_15_a_transmission_below_the_serial_singularity_is_refused_and_at_it_passes`
#   passes exactly 1e-6 and refuses the next float below.
# - harness/src/instance.rs, `note_prepared`'s guard `self.id == 0` -> `!= 0`: every table
#   read from a model description has an id of 1 or more, so the mutant sends all of them
#   to `note_set`, which notes the same bits (a cost); the one table with id 0, the
#   default one without a model structure, has no inputs, and its prepared references
#   note what `note_set` notes (every reference another input, `set_other`).
# - harness/src/instance.rs, the Get-after-Set rule's fast paths that fall back to the full
#   check with the same answer: `allows_prepared`'s one-word arm deleted (the general arm
#   gives the same for one word), `approved` -> false and `approve` -> () (no batch is
#   remembered: every Get after a Set is checked reference by reference, a cost), and
#   `approve`'s guard `set_other || refs.len() > 64` with `&&`, or `>` as `==`, `<` or
#   `>=` (it is only called after a batch was allowed, which a set non-input rules out;
#   a batch remembered or not changes only whether the next check is the fast one, and a
#   long one remembered is matched whole like any other: memory, not an answer).
# - core/model/src/kinematics/forward.rs, `step_length`'s range guard `sum > 1e-280 && sum <
#   1e280` with `>` as `==` or `>=`, or `<` as `==`: the guard only chooses between
#   sqrt(sum) and the nested hypot, which give the same norm to rounding wherever no
#   square underflows or overflows; the mutants send plain steps to hypot (a cost), and
#   `issue_15_step_length_is_the_scaled_euclidean_norm_at_any_scale` checks the extremes,
#   where only hypot is right. `sum < 1e280` -> `<=` differs at exactly 1e280, where the
#   two agree as well.
# - core/model/src/kinematics/forward.rs, `residual_and_jacobian`'s `len > 0.0` -> `>=`
#   differs only when a Gauss-Newton iterate puts a plate tip exactly on its elbow, a
#   coupler of zero length. Killed since (12-25) by
#   `issue_15_a_tip_on_its_elbow_gives_a_zero_row_not_nan`, which calls the function there.
# - harness/src/instance.rs, `before_get`'s `any_set && !approved(..)` -> `||`: with nothing
#   set, every read is allowed either way; the mutant runs the per-reference check (which
#   allows it) and remembers an approval with no input bits, which no later state matches
#   (a set of inputs sets a bit, a set of anything else rules approvals out).
# - harness/src/instance.rs, `get_real_prepared`'s usual case `(!any_set ||
#   allows_prepared(..))` -> `&&`: after a Set, every prepared read then takes the checked
#   path, which asks the same rule and gives the same answer (a cost).
# - core/trajectory/src/time_law.rs, the C3 law's `t < big_t - tau` -> `<=`: at t = T - tau
#   the cruise and the last blend meet with the same lambda, rate, acceleration (0) and
#   jerk (0): the law is C3 there by construction, so the two branches agree to rounding.
# Timeouts and equivalents found by the runs of 12-24:
# - core/trajectory/src/shape.rs, `powi`: `while e > 0` -> `>=` loops forever: a timeout,
#   not a pass.
# - core/trajectory/src/shape.rs, `powi`: `n < 0` -> `n <= 0`. For n = 0 the loop does not
#   run and the result is 1 whichever base it starts from.
# - fmu/glue/src/importer.rs (test support), `Drop for Slave`: the body deleted, or its
#   `!self.c.is_null()` inverted, leaked the tests' FMU instance, which nothing saw.
#   Killed since (12-25): fmi2FreeInstance is logged in logCalls (as every other call),
#   and `issue_15_dropping_a_slave_frees_its_instance` (fmu/controller/tests/abi.rs)
#   reads that message from a log kept past the drop.
# - fmu/controller/src/controller.rs, the planned reads' fast paths (the --in-diff run of
#   the 12-24 late changes): `pending_samples` -> false or any of its arms deleted (the
#   batch then takes `pending_reals`, which reads the same sample), `get_planned_reals`'
#   `plan.kind == plan::SAMPLE` -> `!=` or `!evaluated` -> `evaluated` (the next path or
#   the general one answers with the same bits), its guard `Some(running) if evaluated` ->
#   false (`current()` finds the tick evaluated and returns it without ticking again). A
#   cost each, not a behaviour; which plan a batch gets is checked by
#   `issue_15_each_usual_batch_gets_its_plan`, which kills `plan_reals` -> Default and
#   its `&=` -> `|=`.
# - fmu/glue/src/model.rs, the default `Model::plan_reals` -> `Default::default()`: the
#   default plan is `RealPlan::NONE`, the same value.
# - harness/src/exchange.rs, `Exchange::direct_reals`, `Gets::ready_direct` and
#   `Sets::ready_direct` -> None, and harness/src/master.rs `Run::direct_ops` -> (): the
#   Gauss-Seidel point then runs every group through
#   `Exchange::run`, which moves the same bits in the same calls (a cost, as the
#   `get_stored`/`set_stored` note above). Likewise `Batch::ready_direct` -> None or its
#   `!r.is_empty()` -> `r.is_empty()` (no direct operation: ranges are never empty), and
#   its `self.all_known && ..` -> `||`: after the exchange at t_0 every Get batch has read
#   its slots and every source is known, so `all_known` is already true there.
# - harness/src/instance.rs, `Feedthrough::prepare`'s common dependency word: its guard
#   `self.words == 1 && rest...all(..)` -> false, or `==` -> `!=` (no common word is kept
#   for one word, or one is kept for several, where `allows_prepared` never reads it):
#   every read then tests each reference's word, with the same answer (a cost; the
#   common word's test itself is killed by the issue 13 rule test).
# - fmu/glue/src/error.rs, `CallError::status`'s arm for a model failure deleted: it made a
#   model's Discard outside fmi2DoStep an fmi2Error. Settled on 12-25 as fmi2Discard with
#   the instance left in its state (FMI 2.0, 2.1.3, allows a Discard from other calls in
#   co-simulation), and killed since by
#   `issue_15_a_model_discard_outside_a_step_is_a_discard_and_the_instance_goes_on`.
# - harness/src/main.rs, `progress: !self.no_progress` with the `!` deleted: indicatif
#   draws the bar only on a terminal, where no test runs the binary; killed since (12-25)
#   by `issue_15_no_progress_turns_the_bar_off_and_its_absence_on`, on the option itself.
# Found by the --in-diff runs of the 12-24 night:
# - harness/src/master.rs, `Run::prove_point` -> None: no proven point, so every point runs
#   the checked loop, which makes the same calls in the same order and moves the same bits
#   (a cost: the master's 451 instructions per step become 582, scripts/fmi-overhead.sh).
#   The proof and the proven loop are killed by the tests in harness/src/proven.rs.
# - core/control/src/controller.rs, `Tick::compute`'s guard `p.reference ==
#   reference_bits(reference)` -> false (the full control run of the night): the tick never
#   uses a preparation of `Controller::prepare` and computes its reference part itself,
#   with the same bits (what `a_prepared_tick_is_bit_identical_to_an_unprepared_one`
#   asserts); the preparation's point is that the runtime does it after sending the torque,
#   a cost. Its `!=` twin is killed: a preparation used for another reference gives wrong
#   bits (`a_tick_with_another_reference_ignores_the_preparation`).
# Found by the trajectory group's whole run (12-24 night and 12-25):
# - core/trajectory/src/spec.rs, `default_start` -> [0.0; 3]: the function returns
#   [0.0, 0.0, 0.0], the same array. (Its other mutants are killed by
#   `issue_15_a_program_without_a_start_starts_at_home` in core/trajectory/tests/programs.rs.)
# - core/trajectory/src/strategies.rs, `config`'s three "delete field" mutants (`cases`,
#   `rng_seed`, `failure_persistence`): mutants.toml excludes the proptest configuration
#   ('ProptestConfig'), but cargo-mutants 27.1.0 applies no name filter to struct-field
#   deletions (sourcefrog/cargo-mutants#632; its fix, #634, is not in 27.1.0), so they
#   are still generated. Each only runs other or more random cases, which the tests pass.
# Found by the fmu and model groups' whole runs (12-25, at bbdc361):
# - fmu/controller/src/limits.rs, `quoted`: `end -= 1` -> `/=` never leaves a byte that is
#   not a character boundary (end stays where it is): a timeout, not a pass.
# - fmu/controller/src/controller.rs, do_step's tick loop `<` -> `>`: once a tick lies past
#   the step's cutoff the loop runs ticks for ever (its `<=` twin is in the notes above):
#   a timeout, not a pass.
# - fmu/plant/src/plant.rs, do_step's sub-step bound `n > MAX_SUBSTEPS_PER_STEP` -> `==`:
#   a step that needs more than the bound is then integrated, 1e7 RK4 sub-steps and more:
#   a timeout, not a pass (`>=` is killed by the test of exactly the bound).
# Found by the harness group's whole run (12-25, at d62eb22):
# - harness/src/order.rs, `find_algebraic_loop`'s `*next += 1` -> `*= 1`: the search then
#   visits the first successor for ever (found on 12-18, not noted here until now): a
#   timeout, not a pass.
# - harness/src/instance.rs, `note_prepared`'s multi-word `*w |= b` -> `&=` (more than 64
#   inputs): killed since by the by-hand part of
#   `issue_15_prepared_references_follow_the_rule_past_64_inputs`, which sets an input
#   past bit 64 prepared as well as by reference.

set -euo pipefail
cd "$(dirname "$0")/.."

if ! cargo mutants --version >/dev/null 2>&1; then
    echo "installing cargo-mutants into $(dirname "$(command -v cargo)")"
    cargo install --locked cargo-mutants
fi

jobs="${MUTANTS_JOBS:-1}"
out_root="${MUTANTS_OUT:-target/mutants}"

# group -> packages whose code is mutated, and packages whose tests judge its mutants: the
# package itself and those that build on it (the cross-crate property tests of dualv-tests
# guard the model and the controller; the FMUs' C-ABI tests guard the glue).
packages_of() {
    case "$1" in
    model) echo "dualv-model" ;;
    trajectory) echo "dualv-trajectory" ;;
    control) echo "dualv-control" ;;
    fmu) echo "dualv-fmi2 dualv-controller-fmu dualv-plant-fmu" ;;
    harness) echo "dualv-harness" ;;
    *)
        echo "unknown group '$1' (expected model, trajectory, control, fmu or harness)" >&2
        return 1
        ;;
    esac
}
tests_of() {
    case "$1" in
    model) echo "dualv-model dualv-tests dualv-trajectory dualv-control" ;;
    trajectory) echo "dualv-trajectory dualv-control" ;;
    control) echo "dualv-control dualv-tests" ;;
    fmu) echo "dualv-fmi2 dualv-controller-fmu dualv-plant-fmu" ;;
    harness) echo "dualv-harness" ;;
    esac
}

run_group() {
    local group="$1"
    shift
    local args=(--config mutants.toml --output "$out_root/$group")
    # Without debuginfo each mutant's build is about a quarter shorter (model group, 2
    # shared cores: 30-34 s against 40-47 s), and the same tests at the same opt-level
    # judge it. In place, the worktree's target then holds its test builds without
    # debuginfo, hence the worktree of its own: a plain cargo test there would rebuild them
    # once (CARGO_PROFILE_TEST_DEBUG=true keeps them).
    local env_args=("CARGO_PROFILE_TEST_DEBUG=${CARGO_PROFILE_TEST_DEBUG:-false}")
    if [ "${MUTANTS_IN_PLACE:-0}" = 1 ]; then
        args+=(--in-place)
    else
        args+=(--jobs "$jobs")
    fi
    local p
    for p in $(packages_of "$group"); do args+=(--package "$p"); done
    for p in $(tests_of "$group"); do args+=(--test-package "$p"); done
    for p in "$@"; do args+=(--file "$p"); done
    # shellcheck disable=SC2206 # word splitting of the extra options is intended
    args+=(${MUTANTS_ARGS:-})
    mkdir -p "$out_root/$group"
    echo "== cargo mutants: $group ${*:-(all files)}"
    env "${env_args[@]}" cargo mutants "${args[@]}"
}

if [ "$#" -eq 0 ]; then
    status=0
    for group in model trajectory control fmu harness; do
        run_group "$group" || status=$?
    done
    exit "$status"
fi
group="$1"
shift
packages_of "$group" >/dev/null
run_group "$group" "$@"
