# Gate a rig repository's gain files: every change is re-verified by check-gains.
- id: check-gains
  name: umbilical-design check-gains
  description: Re-derive every criterion of the changed gain files (exit 1 on a failed criterion, 2 on a malformed file).
  entry: umbilical-design check-gains
  language: python
  files: (^|/)gains[^/]*\.toml$
  pass_filenames: true
