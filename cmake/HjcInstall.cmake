# Install and export rules (find_package(hjc) -> hjc::hjc). Filled in by the
# library/packaging work; kept separate so the top-level file stays readable.
