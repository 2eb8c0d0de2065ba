"""What users see: terminal summaries, progress bars, plots and reports."""
