# GitHub Actions: check the MOOS-IvP missions of a repository on every push and pull request; the
# findings appear in code scanning (Security > Code scanning, and on the pull request's diff) and
# as annotations. Copy this file to .github/workflows/ivpc.yml. See docs/editors.md.
name: ivpc
on:
  push:
  pull_request:
permissions:
  contents: read
  security-events: write # upload-sarif writes code scanning results
jobs:
  check:
    runs-on: ubuntu-latest
    steps:
      - uses: actions/checkout@v4
      - uses: actions/setup-python@v5
        with:
          python-version: "3.11"
      - name: Install ivpc
        # Pin what you tested: a release, or this repository at a tag (pip install git+URL@TAG).
        run: pip install ivpc
      - name: Check the missions (SARIF)
        # Exit 1 means findings (they go to code scanning); 2 or more is a real failure.
        run: ivpc check . --format sarif --output ivpc.sarif || [ $? -eq 1 ]
      - name: Upload to code scanning
        if: always()
        uses: github/codeql-action/upload-sarif@v3
        with:
          sarif_file: ivpc.sarif
          category: ivpc
      - name: Annotate and fail on errors
        run: ivpc check . --format github
