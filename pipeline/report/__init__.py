"""The report stage: the scenario comparison (Figs 16-19, 21) and the report (Markdown and HTML)."""
