"""Report: the paper against the pipeline, and the forensics of its filtered numbers.

The paper against the pipeline, number by number, with the reason for each difference; the
report's other sections; the forensics of the paper's filtered numbers under each sensor
hypothesis; Markdown tables; the front page and the tables as HTML pages.

Start here:

- :func:`gyroakf.report.pages.findings`: what a run found, in three sentences.
- :func:`gyroakf.report.markdown.table`: a Markdown table of the report's rows.

Modules, each with its public functions:

forensic
    Forensics of the paper's filtered numbers: for each printed number, the filter parameter
    or the metric definition that reproduces it on a dataset.
    Public: printed_targets, log_roots, run_kf, run_akf, variance_definitions,
    error_definitions, adev_definitions, method_parameter, forensics, verdict, verdicts
forensic_summary
    The forensics of the paper's filtered numbers across the sensor hypotheses, in words:
    for each printed number, what explains it on each simulated dataset
    (:mod:`gyroakf.report.forensic`), as summary sentences, a table and a Markdown page.
    Public: needed_text, summary, hypothesis_label, render_markdown, hypotheses
markdown
    Markdown tables of the reports, by tabulate's ``pipe`` format (what pandas'
    ``DataFrame.to_markdown`` calls), without importing pandas.
    Public: table
pages
    The report's front page and its tables as pages a browser shows: what the run found in
    three sentences, the paper's filtered ratios beside ours, self-contained HTML tables.
    Public: ratio_points, findings, html_table, findings_html, html_page, section_tables,
    reproduction_blocks
reproduction
    Paper-versus-pipeline comparison: every number of the paper, ours, and why they differ.
    Public: pct, comparison, cause_note, duration_text, drift_statement, render_markdown,
    inconsistencies
sections
    The reproduction report's sections beside the paper's numbers, as Markdown lines: the
    data (quality, calibration, logs), the Monte Carlo replicates, the baselines, the
    noise-versus-lag trade-off, every model source and the noise models side by side.
    Public: data_section, delay_lines, logs_section, replication_section, baselines_section,
    tradeoff_section, sources_section, noise_model_section
"""
