"""One module per subcommand, each with run(argv) -> int."""
