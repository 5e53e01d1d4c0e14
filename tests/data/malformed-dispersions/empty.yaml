# Malformed on purpose (empty): see tests/scenario/malformed.rs.
