"""The main job's report: tables, weight maps, outputs and tracking plots (``run_report``)."""
