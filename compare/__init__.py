"""compare — metrics, the paraxial-vs-Mitsuba suite, the cost study, the report and the CLI."""
