rule video:
    """One episode of one trained policy in every scene (flat ground and the robustness
    scenes), each an animated GIF with a JSON sidecar: provenance, whether and when the robot
    fell. One job per policy: the scenes share its start-up."""
    input:
        policy=DELIVERED_POLICY,
    output:
        gifs=[
            report(
                f"results/videos/{{configuration}}/seed{{seed}}/{scenario}.gif",
                caption="../report/video.rst",
                category="Videos",
                subcategory="{configuration}",
                labels={"seed": "{seed}", "scenario": scenario},
            )
            for scenario in SNAPSHOT_SCENARIOS
        ],
        meta=expand(
            "results/videos/{{configuration}}/seed{{seed}}/{scenario}.json",
            scenario=SNAPSHOT_SCENARIOS,
        ),
    params:
        out=lambda wildcards, output: os.path.dirname(output.meta[0]),
        scenarios=" ".join(SNAPSHOT_SCENARIOS),
        options=cli_options(config["videos"]),
    log:
        "results/logs/videos/{configuration}/seed{seed}.log",
    benchmark:
        "results/benchmarks/videos/{configuration}/seed{seed}.tsv"
    threads: 1
    resources:
        mem_mb=1000,
    shell:
        "mlpcpg video --checkpoint {input.policy} --scenario {params.scenarios}"
        " --out {params.out} {params.options} > {log} 2>&1"
