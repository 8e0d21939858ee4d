# the lint of server/openapi.json by tests/contract/validate.mjs: Redocly's
# recommended rules; every warning fails the test
extends:
  - recommended
rules:
  no-invalid-media-type-examples: error
  operation-operationId: error
  operation-summary: error
