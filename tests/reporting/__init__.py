"""Reports, plots and figures (matplotlib; the browser test needs headless Chromium)."""
