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
- {id: mu-above-one, args: [run, --config, "{case:mu_above_one.toml}"], expect: [prey.mu]}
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
- {id: alias-bomb, args: [run, --config, "{case:alias_bomb.yaml}"], expect: [food.position]}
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
