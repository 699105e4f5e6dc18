# pre-commit hooks of ivpc (https://pre-commit.com). In your repository's .pre-commit-config.yaml:
#   repos:
#     - repo: <this repository's URL>
#       rev: <a tag or commit>
#       hooks:
#         - id: ivpc-check
# See docs/editors.md ("pre-commit").
- id: ivpc-check
  name: ivpc check
  description: >-
    Check the MOOS-IvP missions the changed files belong to: a plug file or a behavior file is
    checked through the mission that includes or names it (the fleet file that runs it, with each
    vehicle's macros), never alone.
  entry: ivpc check --missions
  language: python
  files: '\.(moos|bhv|xmoos|xbhv)$|(^|/)(fleet[^/]*|ivpc)\.toml$'
  require_serial: true
