rule walk_check:
    """The walk checks of one trained policy in every mode (mlpcpg.evaluation.walk_checks):
    plain, heading hold, and yaw-rate commands of +0.5 and -0.5 rad/s, one JSON each."""
    input:
        policy=DELIVERED_POLICY,
    output:
        checks=expand(
            "results/walk_checks/{{configuration}}/seed{{seed}}/{mode}.json",
            mode=WALK_CHECK_MODES,
        ),
    params:
        commands=walk_check_commands,
    log:
        "results/logs/walk_checks/{configuration}/seed{seed}.log",
    benchmark:
        "results/benchmarks/walk_checks/{configuration}/seed{seed}.tsv"
    threads: 1
    resources:
        mem_mb=1000,
    shell:
        "( {params.commands} ) > {log} 2>&1"


rule walk_check_table:
    """Every policy's walk checks in one table (Markdown, and CSV with every number)."""
    input:
        walk_check_files(),
    output:
        md=report(
            "results/tables/walk_checks.md",
            caption="../report/walk_checks.rst",
            category="Tables",
            labels={"table": "walk_checks.md"},
        ),
        csv="results/tables/walk_checks.csv",
    log:
        "results/logs/walk_check_table.log",
    threads: 1
    resources:
        mem_mb=500,
    shell:
        "mlpcpg walk-check-table --checks {input} --out {output.md} > {log} 2>&1"
