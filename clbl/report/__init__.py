"""Writing results a person can open: image files, metrics JSON, HTML report."""
