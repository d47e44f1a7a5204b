"""The leaf layer: what every domain may use and what imports nothing else of cavefrag.

Errors and message helpers, hashing, stage names, number checks, constants, rounding, the schema,
text/YAML readers and file writers, progress and logging (docs/architecture.md)."""
