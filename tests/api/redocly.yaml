# How tests/api lints schemas/openapi.json (the ctest api_openapi_lint): Redocly's recommended
# rules with every warning an error (recommended-strict is the same rule set), so that an
# operation added without an operationId, a security requirement or a 4XX answer fails the test.
extends:
  - recommended-strict
rules:
  # The project states no license (there is no LICENSE file); naming one in info would be untrue.
  info-license: off
