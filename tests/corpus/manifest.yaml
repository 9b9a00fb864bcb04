# The bad-input corpus: each case is one `baitball` command line that must be refused.
#
#   id      unique name of the case
#   args    the command line after `baitball`; placeholders:
#             {case:NAME}  the data file cases/NAME
#             {cases}      the cases/ directory itself
#             {out}        an existing output directory holding a previous run
#             {file}       an existing regular file (beside {out})
#             {tmp}        an empty scratch directory
#             {big}        a generated 2 MiB config file (comments only)
#           `--out {out}` is appended when args hold no --out.
#   expect  strings the single stderr line must contain (the field or the file)
#
# Every case must exit non-zero with exactly one line on stderr, no traceback, and
# leave {out} and {file} byte for byte and mtime for mtime as they were.
# /proc and /sys stand for unwritable locations: the tests run as root, for whom
# chmod does not stop a write, but no one can create a directory in /proc or /sys.

# -- wrong types ------------------------------------------------------------------------
- {id: type-dt-string, args: [run, --config, "{case:type_dt_string.yaml}"], expect: [sim.dt, "'fast'"]}
- {id: type-count-float, args: [run, --config, "{case:type_count_float.yaml}"], expect: [prey.count]}
- {id: type-mode-number, args: [run, --config, "{case:type_mode_number.yaml}"], expect: [sim.mode]}
- {id: type-controller-unknown, args: [run, --config, "{case:type_controller_unknown.yaml}"], expect: [controller.kind, pid]}
- {id: type-position-short, args: [run, --config, "{case:type_position_short.toml}"], expect: [food.position]}
- {id: type-section-scalar, args: [run, --config, "{case:type_section_scalar.yaml}"], expect: ["sim:"]}
- {id: type-top-level-list, args: [run, --config, "{case:type_top_level_list.yaml}"], expect: [type_top_level_list.yaml, mapping]}
- {id: type-bool-for-enum, args: [run, --config, "{case:type_bool_for_enum.toml}"], expect: [predators.estimator]}
- {id: type-center-strings, args: [run, --config, "{case:type_center_strings.yaml}"], expect: [prey.start.center]}
- {id: type-count-list, args: [run, --config, "{case:type_count_list.toml}"], expect: [prey.count]}
- {id: set-count-word, args: [run, --set, prey.count=many], expect: [prey.count, "'many'"]}

# -- negative, zero, NaN, infinite, out of range -----------------------------------------
- {id: neg-dt, args: [run, --config, "{case:neg_dt.yaml}"], expect: [sim.dt]}
- {id: zero-dt, args: [run, --config, "{case:zero_dt.toml}"], expect: [sim.dt]}
- {id: nan-dt, args: [run, --config, "{case:nan_dt.yaml}"], expect: [sim.dt, finite]}
- {id: nan-t-max-toml, args: [run, --config, "{case:nan_t_max.toml}"], expect: [sim.t_max, finite]}
- {id: inf-v-max, args: [run, --config, "{case:inf_v_max.yaml}"], expect: [predators.v_max, finite]}
- {id: neg-r-kill, args: [run, --config, "{case:neg_r_kill.yaml}"], expect: [prey.r_kill]}
- {id: zero-prey, args: [run, --config, "{case:zero_prey.yaml}"], expect: [prey.count]}
- {id: set-neg-predators, args: [run, --set, predators.count=-5], expect: [predators.count]}
- {id: set-nan-dt, args: [run, --set, sim.dt=.nan], expect: [sim.dt, finite]}
- {id: dt-above-max, args: [run, --config, "{case:dt_above_max.yaml}"], expect: [sim.dt, "0.5"]}
- {id: mu-zero, args: [run, --config, "{case:mu_zero.toml}"], expect: [prey.mu]}
- {id: u1-margin-below-one, args: [run, --config, "{case:u1_margin_below_one.yaml}"], expect: [vehicle.u1_margin]}
- {id: neg-jitter, args: [run, --config, "{case:neg_jitter.yaml}"], expect: [prey.start.jitter]}
- {id: neg-gain, args: [run, --config, "{case:neg_gain.yaml}"], expect: [controller.paper.k1]}
- {id: huge-teams, args: [run, --config, "{case:huge_teams.yaml}"], expect: [out of memory, prey.count, predators.count]}

# -- inconsistent radii -------------------------------------------------------------------
- {id: r2-below-r-kill, args: [run, --config, "{case:r2_below_r_kill.yaml}"], expect: [predators.r2, prey.r_kill]}
- {id: r-d-above-r2, args: [run, --config, "{case:r_d_above_r2.yaml}"], expect: [prey.r_d, predators.r2]}
- {id: r3-below-r-kill, args: [run, --config, "{case:r3_below_r_kill.toml}"], expect: [predators.r3, prey.r_kill]}
- {id: set-r2-below-r-kill, args: [run, --set, predators.r2=0.1], expect: [predators.r2, prey.r_kill]}

# -- unknown keys at every level ----------------------------------------------------------
- {id: unknown-top, args: [run, --config, "{case:unknown_top.yaml}"], expect: [simulation, unknown key]}
- {id: unknown-section-key, args: [run, --config, "{case:unknown_section_key.yaml}"], expect: [sim.dtt, unknown key]}
- {id: unknown-nested-key, args: [run, --config, "{case:unknown_nested_key.yaml}"], expect: [prey.start.centre, unknown key]}
- {id: unknown-gain, args: [run, --config, "{case:unknown_gain.toml}"], expect: [controller.paper.k3, unknown key]}
- {id: unknown-aliased-section-key, args: [run, --config, "{case:unknown_aliased_section_key.yaml}"], expect: [controller.jiang-nijmeijer.gama, unknown key]}
- {id: set-unknown-key, args: [run, --set, sim.foo=1], expect: [sim.foo, unknown key]}
- {id: set-unknown-deep-key, args: [run, --set, nonexistent.deep.key=1], expect: [nonexistent, unknown key]}

# -- malformed, empty and binary files ----------------------------------------------------
- {id: malformed-yaml-unclosed, args: [run, --config, "{case:malformed_unclosed.yaml}"], expect: [malformed_unclosed.yaml, malformed YAML]}
- {id: malformed-yaml-tab, args: [run, --config, "{case:malformed_tab_indent.yaml}"], expect: [malformed_tab_indent.yaml, malformed YAML]}
- {id: malformed-toml, args: [run, --config, "{case:malformed.toml}"], expect: [malformed.toml, malformed TOML]}
- {id: duplicate-key-toml, args: [run, --config, "{case:duplicate_key.toml}"], expect: [duplicate_key.toml, malformed TOML]}
- {id: duplicate-section-yaml, args: [run, --config, "{case:duplicate_section.yaml}"], expect: [duplicate_section.yaml, duplicate key, "'sim'"]}
- {id: empty-yaml, args: [run, --config, "{case:empty.yaml}"], expect: [empty.yaml, empty]}
- {id: empty-toml, args: [run, --config, "{case:empty.toml}"], expect: [empty.toml, empty]}
- {id: comments-only-yaml, args: [run, --config, "{case:comments_only.yaml}"], expect: [comments_only.yaml, empty]}
- {id: binary-file, args: [run, --config, "{case:binary.bin}"], expect: [binary.bin, not a text file]}
- {id: nul-bytes, args: [run, --config, "{case:nul_bytes.yaml}"], expect: [nul_bytes.yaml, malformed YAML]}
- {id: utf16-file, args: [run, --config, "{case:utf16.yaml}"], expect: [utf16.yaml, not a text file]}
- {id: image-as-config, args: [run, --config, "{case:image_as_config.yaml}"], expect: [image_as_config.yaml, not a text file]}
- {id: python-object-tag, args: [run, --config, "{case:python_object_tag.yaml}"], expect: [python_object_tag.yaml, python/object]}
- {id: python-name-tag, args: [run, --config, "{case:python_name_tag.yaml}"], expect: [python_name_tag.yaml, python/name]}
- {id: alias-bomb, args: [run, --config, "{case:alias_bomb.yaml}"], expect: [alias_bomb.yaml, "once its aliases are expanded"]}
- {id: too-large, args: [run, --config, "{big}"], expect: [big.yaml, too large]}

# -- files that are not config files ------------------------------------------------------
- {id: config-is-directory, args: [run, --config, "{cases}"], expect: [cases, is a directory]}
- {id: config-missing, args: [run, --config, "{tmp}/missing.yaml"], expect: [missing.yaml, no such file]}
- {id: config-is-a-device, args: [run, --config, /dev/zero], expect: [/dev/zero, not a regular file]}

# -- unusable output locations ------------------------------------------------------------
- {id: out-is-a-file, args: [run, --out, "{file}"], expect: [--out, not a directory]}
- {id: out-parent-is-a-file, args: [run, --out, "{file}/sub"], expect: [--out, not a directory]}
- {id: out-under-proc, args: [run, --out, /proc/baitball-corpus/out], expect: [--out, /proc/baitball-corpus/out, not writable]}
- {id: out-under-sys, args: [run, --out, /sys/baitball-corpus], expect: [--out, /sys/baitball-corpus, not writable]}
- {id: track-out-is-a-file, args: [track, --out, "{file}"], expect: [--out, not a directory]}
- {id: track-out-under-proc, args: [track, --out, /proc/baitball-corpus], expect: [--out, not writable]}

# -- command-line arguments ---------------------------------------------------------------
- {id: set-without-equals, args: [run, --set, sim.dt], expect: [--set, "'sim.dt'", KEY=VALUE]}
- {id: set-empty-key, args: [run, --set, "=5"], expect: [--set, empty key]}
- {id: set-empty-key-part, args: [run, --set, "sim..dt=1"], expect: [--set, empty key]}
- {id: set-unparsable-value, args: [run, --set, "prey.count=[1,"], expect: [--set, prey.count, cannot parse]}
- {id: unknown-preset, args: [run, --preset, nope], expect: [--preset, "'nope'", unknown preset]}
- {id: negative-seed, args: [run, --seed, "-1"], expect: [--seed, ">= 0"]}
- {id: seed-not-a-number, args: [run, --seed, abc], expect: [--seed, "'abc'"]}
- {id: track-negative-dt, args: [track, --dt, "-1"], expect: [--dt]}
- {id: track-nan-t-end, args: [track, --t-end, nan], expect: [--t-end]}
- {id: track-unknown-controller, args: [track, --controller, pid], expect: [--controller, pid]}
- {id: unknown-command, args: [frobnicate], expect: [frobnicate]}

# -- a run is a transaction: a second writer, a directory of the user's ---------------------
# setup: lock-out holds {out}'s lock (as a running `baitball run` would) during the case
- {id: out-held-by-another-writer, setup: lock-out, args: [run, --set, sim.t_max=1], expect: ["in use by baitball corpus (pid", "wait for it"]}
- {id: plot-held-by-another-writer, setup: lock-out, args: [plot, "{out}"], expect: ["in use by baitball corpus"]}
- {id: out-holds-the-users-files, args: [run, --out, "{cases}"], expect: [--out, "which this command did not write"]}
- {id: out-is-the-current-directory, args: [run, --out, .], expect: [--out, "name a directory"]}

# -- magnitudes the arithmetic cannot carry -------------------------------------------------
- {id: overflow-start-center, args: [run, --set, "prey.start.center=[1e308,1e308]"], expect: [prey.start.center, "each coordinate must be within"]}
- {id: overflow-arena, args: [run, --set, sim.arena=1e300], expect: [sim.arena]}
- {id: overflow-food, args: [run, --set, "food.position=[-1e200, 0]"], expect: [food.position]}
- {id: overflow-gain, args: [run, --config, "{case:overflow_gain.yaml}"], expect: [controller.paper.k1]}
- {id: overflow-radius-toml, args: [run, --config, "{case:overflow_radius.toml}"], expect: [predators.r_sense]}
- {id: overflow-speed, args: [run, --set, predators.v_max=1e30], expect: [predators.v_max]}

# -- unbounded work ---------------------------------------------------------------------------
- {id: dt-denormal, args: [run, --set, sim.dt=5e-324], expect: [sim.dt]}
- {id: dt-relative-to-t-max, args: [run, --set, sim.t_max=1e7, --set, sim.dt=1e-5], expect: [sim, "t_max / dt", steps]}
- {id: steps-over-budget, args: [run, --set, sim.t_max=1e6, --set, sim.dt=0.01], expect: ["--max-steps", "of work"]}
- {id: steps-over-a-lowered-budget, args: [run, --max-steps, "100"], expect: ["--max-steps", "3,000 steps"]}
- {id: record-over-budget, args: [run, --set, prey.count=20000, --set, prey.start.spacing=0.04, --set, "prey.start.cols=null"], expect: ["--max-record-mb", "MB"]}
- {id: sweep-too-many-points, args: [sweep, "{case:sweep_many_points.yaml}", --dry-run], expect: [sweep_many_points.yaml, "1,000,000 points"]}
- {id: animate-tiny-speed, args: [animate, "{case:run_ok}", --speed, "1e-300", --out, "{tmp}/a.gif"], expect: [--speed, --max-frames]}
- {id: dask-not-an-address, args: [sweep, "{case:sweep_ok.yaml}", --scheduler, "not-an-address"], expect: [--scheduler, "PROTOCOL://HOST:PORT"]}
- {id: dask-refused-port, args: [sweep, "{case:sweep_ok.yaml}", --scheduler, "tcp://127.0.0.1:9", --timeout, "2", --out, "{tmp}/sw"], expect: [--scheduler, cannot connect]}
- {id: track-too-many-steps, args: [track, --t-end, "1e9", --dt, "1e-6"], expect: [--t-end, control steps]}

# -- readers check what they read ------------------------------------------------------------
- {id: plot-traj-wrong-dtype, args: [plot, "{case:run_bad_dtype}"], expect: [trajectory.npz, pred_state, expected integers]}
- {id: view-traj-nan, args: [view, "{case:run_nan}", --out, "{tmp}/r.html"], expect: [trajectory.npz, prey_pos, NaN]}
- {id: animate-traj-wrong-shape, args: [animate, "{case:run_bad_shape}", --out, "{tmp}/a.gif"], expect: [trajectory.npz, pred_state, expected shape]}
- {id: plot-state-out-of-range, args: [plot, "{case:run_state_range}"], expect: [pred_state, "0..4"]}
- {id: view-summary-nan, args: [view, "{case:run_summary_nan}", --out, "{tmp}/r.html"], expect: [summary.json, NaN]}
- {id: plot-summary-counts, args: [plot, "{case:run_summary_counts}"], expect: [summary.json, "killed + escaped + alive"]}
- {id: view-files-of-two-runs, args: [view, "{case:run_mixed}", --out, "{tmp}/r.html"], expect: [summary.json, n_prey, different runs]}
- {id: report-foreign-row, args: [report, "{case:sweep_foreign_row}", --out, "{tmp}/rep"], expect: [runs.jsonl, line 2, seed]}
- {id: report-bad-manifest, args: [report, "{case:sweep_bad_manifest}", --out, "{tmp}/rep"], expect: [manifest.json, n_runs]}

# -- loose types ------------------------------------------------------------------------------
- {id: set-count-bool, args: [run, --set, prey.count=true], expect: [prey.count, "True"]}
- {id: set-count-string, args: [run, --set, "prey.count=\"16\""], expect: [prey.count, "'16'"]}
- {id: set-position-set, args: [run, --set, "food.position=!!set {1, 2}"], expect: [food.position, set]}
- {id: duplicate-merge-keys, args: [run, --config, "{case:duplicate_merge_keys.yaml}"], expect: [duplicate_merge_keys.yaml, "duplicate key '<<'"]}
- {id: seed-float, args: [run, --seed, "1.5"], expect: [--seed, "'1.5'"]}
- {id: seed-exponent, args: [run, --seed, "1e3"], expect: [--seed, non-negative integer]}
- {id: sweep-root-seed-float, args: [sweep, "{case:sweep_root_seed_float.yaml}", --dry-run], expect: [root_seed, non-negative integer]}

# -- OS errors ---------------------------------------------------------------------------------
- {id: out-dangling-symlink, args: [run, --out, "{case:dangling_link}"], expect: [--out, dangling symbolic link]}
- {id: out-name-too-long, args: [run, --out, "{tmp}/xxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxx"], expect: [--out, too long]}
- {id: view-out-a-device, args: [view, "{case:run_ok}", --out, /dev/null], expect: [--out, /dev/null, not a regular file]}
- {id: animate-out-under-proc, args: [animate, "{case:run_ok}", --out, /proc/baitball-corpus.gif], expect: [--out, not writable]}
- {id: bench-json-under-sys, args: [bench, --quick, --json, /sys/baitball-corpus.json], expect: [--json, not writable]}

# -- bad world geometry: one line naming the obstacle (or the food.motion / world.field key)
- {id: world-bowtie, args: [run, --config, "{case:world_bowtie.yaml}"], expect: ["world.obstacles[0] (polygon)", "crosses itself at (1, 1)"]}
- {id: world-collinear, args: [run, --config, "{case:world_collinear.yaml}"], expect: ["world.obstacles[0] (polygon)", degenerate]}
- {id: world-repeated-points-toml, args: [run, --config, "{case:world_repeated_points.toml}"], expect: ["world.obstacles[0] (polygon)", degenerate]}
- {id: world-outside-arena, args: [run, --config, "{case:world_outside_arena.yaml}"], expect: ["world.obstacles[0] (circle)", "outside the arena"]}
- {id: world-over-prey, args: [run, --config, "{case:world_over_prey.yaml}"], expect: ["world.obstacles[1] (circle)", "covers prey start position 5"]}
- {id: world-over-predator, args: [run, --config, "{case:world_over_predator.yaml}"], expect: ["world.obstacles[0] (polygon)", "covers predator start position 4"]}
- {id: world-over-food, args: [run, --config, "{case:world_over_food.yaml}"], expect: ["world.obstacles[0] (circle)", "covers the food at (6, 6)"]}
- {id: world-across-food-circle, args: [run, --config, "{case:world_across_food_circle.yaml}"], expect: ["world.obstacles[0] (circle)", "across the food's path (circle)"]}
- {id: world-across-food-waypoints, args: [run, --config, "{case:world_across_food_waypoints.yaml}"], expect: ["world.obstacles[0] (polygon)", "across the food's path (waypoints)"]}
- {id: set-world-bowtie, args: [run, --set, "world.obstacles=[{kind: polygon, points: [[0, 0], [2, 2], [2, 0], [0, 2]]}]"], expect: ["world.obstacles[0] (polygon)", "crosses itself"]}
- {id: set-world-outside-arena, args: [run, --set, "world.obstacles=[{kind: circle, center: [0, -9.5], radius: 0.6}]"], expect: ["world.obstacles[0] (circle)", "outside the arena"]}
- {id: food-circle-leaves-arena, args: [run, --config, "{case:food_circle_leaves_arena.yaml}"], expect: [food.motion.radius, leaves the arena]}
- {id: food-linear-leaves-arena-toml, args: [run, --config, "{case:food_linear_leaves_arena.toml}"], expect: [food.motion.velocity, "t_max = 300 s"]}
- {id: food-waypoints-leave-arena, args: [run, --config, "{case:food_waypoints_leave_arena.yaml}"], expect: [food.motion.waypoints, leaves the arena]}
- {id: set-food-random-walk-outside, args: [run, --set, food.motion.kind=random-walk, --set, "food.position=[12, 0]"], expect: [food.position, random-walk food starts outside the arena]}
- {id: world-field-too-many, args: [run, --config, "{case:world_field_too_many.yaml}"], expect: [world.field, "placed only", "of 5 obstacles"]}
- {id: world-field-too-large, args: [run, --config, "{case:world_field_too_large.yaml}"], expect: [world.field, does not fit in the arena]}
- {id: sweep-field-too-many, args: [sweep, "{case:sweep_field_too_many.yaml}", --dry-run], expect: [sweep_field_too_many.yaml, point 1, world.field, placed only]}

# -- bad link settings: one line naming the key
- {id: set-links-loss-above-one, args: [run, --set, prey.links.loss=1.5], expect: [prey.links.loss, "less than or equal to 1"]}
- {id: set-links-delay-negative, args: [run, --set, predators.links.delay=-2], expect: [predators.links.delay, "greater than or equal to 0"]}
- {id: set-links-delay-fraction, args: [run, --set, prey.links.delay=2.5], expect: [prey.links.delay, integer]}
- {id: set-links-bad-share-one, args: [run, --set, predators.links.bad_share=1], expect: [predators.links.bad_share, "less than 1"]}
- {id: set-links-unknown-key, args: [run, --set, prey.links.drop=0.1], expect: [prey.links.drop, unknown key]}

# -- bounded inputs (docs/reliability.md, "Inputs") ---------------------------------------
- {id: int-5000-digits-yaml, args: [run, --config, "{case:int_5000_digits.yaml}"], expect: [int_5000_digits.yaml, "integer of 5000 characters"]}
- {id: int-5000-digits-toml, args: [run, --config, "{case:int_5000_digits.toml}"], expect: [int_5000_digits.toml, "integer too long"]}
- {id: set-int-5000-digits, args: [run, --set, "prey.count=77777777777777777777777777777777777777777777777777777777777777777777777777777777777777777777777777777777777"], expect: [prey.count, "integer of"]}
- {id: alias-cycle, args: [run, --config, "{case:alias_cycle.yaml}"], expect: [alias_cycle.yaml, "alias refers to the node that holds it"]}
- {id: alias-obstacles, args: [run, --config, "{case:alias_obstacles.yaml}"], expect: [alias_obstacles.yaml, "once its aliases are expanded"]}
- {id: deep-nesting, args: [run, --config, "{case:deep_nesting.yaml}"], expect: [deep_nesting.yaml, "nested deeper than 64"]}
- {id: spec-duplicate-swept-key, args: [sweep, "{case:spec_duplicate_swept_key.yaml}", --dry-run], expect: [predators.count, given twice]}
- {id: spec-range-int64-edge, args: [sweep, "{case:spec_range_int64_edge.yaml}", --dry-run], expect: [predators.count.integers, "2^63"]}
- {id: spec-range-float-edge, args: [sweep, "{case:spec_range_float_edge.yaml}", --dry-run], expect: [predators.lambda, "less than or equal to"]}
- {id: field-unplaceable, args: [run, --config, "{case:field_unplaceable.yaml}"], expect: [world.field, cannot fit]}
- {id: track-over-max-steps, args: [track, --t-end, "50000", --dt, "0.01"], expect: [--max-steps]}
