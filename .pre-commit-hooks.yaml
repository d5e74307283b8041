# Gate a rig repository's gain files: every change is re-verified by check-gains against the
# rig's plant file (the truth), so an edit of the file's [plant] copy together with its sections
# cannot pass. The default plant path is plant.toml at the rig repository's root; a rig that keeps
# it elsewhere overrides `args` (docs/ci.md).
- id: check-gains
  name: umbilical-design check-gains
  description: Re-derive every criterion of the changed gain files against the rig's plant file (exit 1 on a failed criterion, 2 on a malformed or unreadable file).
  entry: umbilical-design check-gains
  args: [--plant, plant.toml]
  language: python
  files: (^|/)gains[^/]*\.toml$
  pass_filenames: true
