"""The paper's figures, each a pure function of the pipeline's tables (`make_all_figures`),
and the snapshot rendering behind Fig. 1 and 10 (`record_snapshots`).

Modules: `style` (look, saving), `figure_inputs` (reading the tables, seed statistics),
`panels` (shared panel helpers), one module per figure (`cpg_demo` Fig. 2, `frequency_curve`
Fig. 5, `comparison` Fig. 6, `step_length` Fig. 7, `gait` Fig. 8, `trajectory` Fig. 9,
`overlays` Fig. 1 and 10), `snapshots` (simulation for Fig. 1 and 10), `scene`, `video` and
`video_grid` (rollout videos), `make`, and `figures_cli` (the `mlpcpg figures`, `snapshots`,
`video` and `video-grid` commands).
"""
