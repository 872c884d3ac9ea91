"""The evaluation tables: file names and columns, the contract between evaluations and figures.

Per trained run, `mlpcpg evaluate` writes these CSV files into one evaluation folder
(`results/eval/<configuration>/seed<seed>/` in the pipeline). Every table has the columns
`configuration` and `seed` first. Units: m, s, m/s, rad, rad/s, Hz, N m, J.
`mlpcpg aggregate` reads many such folders and writes the across-seed tables.
"""

from __future__ import annotations

ID_COLUMNS = ("configuration", "seed")
#: Per joint, where its motion comes from (interpret.motion_sources), in pre-tanh action units:
#: the std of the oscillator term r cos(theta), the std of the setpoint chi and chi's mean
#: change per policy step; in cpg_joints.csv and, averaged over the joints, in the walk check.
MOTION_SOURCES = ("oscillation_std", "setpoint_std", "setpoint_step")
#: Per joint, eq. 1's phase velocity taken apart [Hz]: the intrinsic frequency f, the coupling
#: term sum_j eps_ij sin(theta_j - theta_i - phi_ij) / 2 pi and the phase feedback xi_i / 2 pi
#: (the measured frequency less the other two); they add up to cpg_joints.csv's `frequency`.
FREQUENCY_SOURCES = ("intrinsic_frequency", "coupling_frequency", "feedback_frequency")
#: The walk check's per-episode means over the joints of the oscillators' frequency (cpg_joints'
#: `frequency`) and of its FREQUENCY_SOURCES [Hz].
WALK_FREQUENCIES = ("oscillator_frequency", *FREQUENCY_SOURCES)
#: The gait readings' columns (mlpcpg.evaluation.gait_readings) start with this; the walk-check
#: table shows GAIT_HEADLINE of them: the worst joint type's share of 1 kHz torque samples at
#: >= 95 % of the limit, the mean change of q-hat per policy step, q-hat's power share above
#: 5 Hz, the lowest foot's 10th-percentile swing apex [m], and the trot coordination.
READING_PREFIX = "gait/"
GAIT_HEADLINE = tuple(READING_PREFIX + name for name in (
    "torque_saturation_max_joint_type", "action_change_per_step", "action_power_above_5hz",
    "clearance_p10_lowest", "trot_coordination"))
#: Beside the tables: how the evaluation was made (evaluate.py), with the training run's
#: provenance (its train config) under `config.checkpoint_provenance`.
PROVENANCE = "provenance.json"

#: File name -> columns (after ID_COLUMNS). `{leg}` expands to FL, FR, RL, RR.
TABLES: dict[str, tuple[str, ...]] = {
    # One row per commanded forward speed (section IV-A, Fig. 6B/C, Fig. 7), from the initial
    # CPG distribution the policy trained with, and for a policy trained from another than the
    # paper's, one more row per speed from the paper's (as_trained false).
    "velocity_sweep.csv": (
        "command_speed",  # [m/s] commanded v_x
        "measured_speed",  # [m/s] steady-state mean v_x (heading frame)
        "cost_of_transport",  # sum_j |tau_j qdot_j| dt / (m g distance), dimensionless
        "step_frequency",  # [Hz] contact spectrum near the touchdown rate; NaN if unreliable
        "step_frequency_note",  # why step_frequency is NaN (empty when it is not)
        "touchdown_frequency",  # [Hz] touchdowns per second of a leg (bounces removed)
        "frequency_feedback",  # [Hz] mean MLP frequency output f
        "step_length_velocity",  # [m] measured_speed / step_frequency
        "step_length_touchdown",  # [m] mean distance between successive touchdowns of a foot
        "hip_amplitude",  # mean CPG amplitude r of the hip-pitch oscillators
        "knee_amplitude",  # mean CPG amplitude r of the knee oscillators
        "duty_FL", "duty_FR", "duty_RL", "duty_RR",  # stance fraction per leg
        "fell",  # bool
        "fell_time",  # [s] when the robot fell; NaN if it did not
        "cpg_start",  # initial CPG distribution of the episodes: paper | locked | none (no CPG)
        "as_trained",  # bool: cpg_start is the one the policy trained with
    ),
    # One row per policy step of the velocity ramp (Fig. 6 D1-D6).
    "velocity_ramp.csv": (
        "time", "command_speed", "measured_speed", "frequency_feedback", "step_frequency",
        "hip_amplitude", "knee_amplitude",
        "tau_hip_roll", "tau_hip_pitch", "tau_knee",  # [N m], front-left leg
        "qd_hip_roll", "qd_hip_pitch", "qd_knee",  # [rad/s], front-left leg
    ),
    # One row per steady policy step at each gait speed 1, 2, 3, 4 m/s (Fig. 8); a speed
    # without steady steps keeps one row with time NaN.
    "gait.csv": (
        "command_speed", "time",
        "phase_FL", "phase_FR", "phase_RL", "phase_RR",  # [rad] hip-pitch CPG phase, wrapped
        "contact_FL", "contact_FR", "contact_RL", "contact_RR",  # bool
        "step_frequency",  # [Hz] measured at this speed (constant within a speed)
        "step_frequency_note",  # why step_frequency is NaN (empty when it is not)
        "fell_time",  # [s] when the robot fell at this speed; NaN if it did not
    ),
    # One row per policy step while following each trajectory (Fig. 9).
    "trajectory.csv": (
        "trajectory", "time", "target_x", "target_y", "x", "y",
        "command_vx", "command_vy", "command_yaw_rate",  # bounded command of section IV-D
        "vx", "vy", "yaw_rate",  # measured, heading frame
    ),
    # One row per trajectory (Fig. 9 summary).
    "trajectory_summary.csv": (
        "trajectory",
        "tracking_error",  # [m] RMS base-target distance while the target moved
        "path_completed",  # fraction of the path followed (reached within 0.3 m)
        "fall_time",  # [s] time of the first fall; NaN if none
        "velocity_tracking_error",  # [m/s] RMS of (command - measured) planar velocity
        "fell",
    ),
    # One row per robustness trial (Fig. 10 shows the snapshots).
    "robustness.csv": (
        "scenario",  # robustness_scenes.SCENES: uneven_terrain | perturbation | stairs | load
        #              (the paper's) | flat | blocks_2cm | ... (the graded terrains)
        "trial", "trial_seed",
        "success",  # no fall and >= progress_fraction of commanded_distance covered
        "no_fall",  # the rule before issue 33: no fall for the whole episode
        "distance",  # [m] along the initial heading
        "commanded_distance",  # [m] commanded speed x episode length
        "velocity_tracking_error",  # [m/s] RMS forward-velocity error
    ),
    # Learned coupling eps_ij and phase bias phi_ij (long format) and per-joint CPG readings.
    "cpg_matrices.csv": ("matrix", "i", "j", "value"),  # matrix: coupling | phase_bias
    "cpg_joints.csv": (
        "command_speed", "joint", "frequency", *FREQUENCY_SOURCES, "amplitude", "phase",
        *MOTION_SOURCES,
    ),
}

#: Columns a table written before they existed may lack (tables.read_table accepts it): a
#: robustness.csv from before issue 33 has no `no_fall` or `commanded_distance`, and its
#: `success` is the old rule, no fall (metrics.robustness_trials reads it under the new one).
ADDED_COLUMNS: dict[str, tuple[str, ...]] = {
    "robustness.csv": ("no_fall", "commanded_distance"),
}

#: Across-seed tables written by `mlpcpg aggregate` into the tables folder.
AGGREGATE_TABLES = (
    "summary.csv",  # configuration, metric, n_seeds, iqm, iqm_ci_low, iqm_ci_high, mean, ...
    "summary.md",
    "per_seed.csv",  # configuration, seed, metric, value
    "claims.csv",  # claim, evidence, verdict (reproduced | not reproduced | inconclusive |
    #                not testable at this budget), configurations, metric, criterion
    "claims.md",
)

#: Columns of the across-seed CSV tables (metric names: mlpcpg/evaluation/metrics.py).
SUMMARY_COLUMNS = (
    "configuration", "metric",
    "n_seeds",  # seeds with a finite value (the smallest stratum of a group metric)
    "iqm", "iqm_ci_low", "iqm_ci_high",  # interquartile mean, 95 % stratified-bootstrap CI
    "mean", "mean_ci_low", "mean_ci_high",
    "strata",  # 1, or the number of member metrics of a group metric
    "seeds",  # space-separated seeds with a finite value
)
PER_SEED_COLUMNS = ("configuration", "seed", "metric", "value")
CLAIMS_COLUMNS = ("claim", "evidence", "verdict", "configurations", "metric", "criterion")

#: Training metrics per run: `metrics.csv` in the run folder (mlpcpg.training.run_folder), with
#: columns step, wall_time_s, train/episode_return, reward/<term>, loss/<name>, eval/<name>.
TRAINING_METRICS = "metrics.csv"
