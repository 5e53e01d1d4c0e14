# Malformed on purpose (non-utf8): see tests/scenario/malformed.rs.
scenario: ../../../scenarios/single-chute-descent.yaml
parameters:
  # ÿþ
