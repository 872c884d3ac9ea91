rule figure:
    """One paper figure, PNG and PDF, from the tables, training curves or snapshots it needs."""
    input:
        unpack(figure_inputs),
    output:
        png=report(
            "paper_figures/{figure}.png",
            caption="../report/figure.rst",
            category="Figures",
            labels={"figure": "{figure}"},
        ),
        pdf="paper_figures/{figure}.pdf",
    params:
        options=figure_options,
        out=lambda wildcards, output: os.path.dirname(output.png),
    log:
        "results/logs/figures/{figure}.log",
    benchmark:
        "results/benchmarks/figures/{figure}.tsv"
    wildcard_constraints:
        figure="|".join(FIGURES),
    threads: 1
    resources:
        mem_mb=1000,
    shell:
        "mlpcpg figures {params.options} --out {params.out} > {log} 2>&1"
