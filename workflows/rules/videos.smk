rule video:
    """One episode of the snapshot policy in one scene (flat ground and the robustness scenes)
    as an animated GIF, with a JSON sidecar: provenance, whether and when the robot fell."""
    input:
        policy=snapshot_policy(),
    output:
        gif=report(
            "results/videos/{scenario}.gif",
            caption="../report/video.rst",
            category="Videos",
            labels={"scenario": "{scenario}"},
        ),
        meta="results/videos/{scenario}.json",
    params:
        out=lambda wildcards, output: os.path.dirname(output.gif),
        options=cli_options(config["videos"]),
    log:
        "results/logs/videos/{scenario}.log",
    benchmark:
        "results/benchmarks/videos/{scenario}.tsv"
    wildcard_constraints:
        scenario="|".join(SNAPSHOT_SCENARIOS),
    threads: 1
    resources:
        mem_mb=1000,
    shell:
        "mlpcpg video --checkpoint {input.policy} --scenario {wildcards.scenario}"
        " --out {params.out} {params.options} > {log} 2>&1"
