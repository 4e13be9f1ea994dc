"""Reports: figures (orbit, errors, dv) and summary.md, written with the command's result.json."""
