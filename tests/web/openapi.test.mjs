// The REST API's OpenAPI document (api/openapi.json) through an independent validator:
// @seriousme/openapi-schema-validator (pinned in package-lock.json), which checks it
// against the OpenAPI 3.1 JSON Schema of the OpenAPI Initiative and resolves its $refs.
// That the document lists exactly the router's routes, methods and statuses is
// tests/api/openapi_test.cpp's part. A broken copy must be refused, so that the validator
// is seen to judge.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { readFile } from 'node:fs/promises';
import { Validator } from '@seriousme/openapi-schema-validator';

const documentPath = new URL('../../api/openapi.json', import.meta.url);

test('the OpenAPI document is valid OpenAPI 3.1', async () => {
  const doc = JSON.parse(await readFile(documentPath, 'utf8'));
  const validator = new Validator();
  const res = await validator.validate(doc);
  assert.equal(validator.version, '3.1');
  assert.equal(res.valid, true, JSON.stringify(res.errors, null, 2));
  // Every $ref resolves.
  const resolved = validator.resolveRefs();
  assert.ok(resolved.paths['/api/v1/sessions'].post.responses['409'].description);
});

test('a broken copy is refused', async () => {
  const doc = JSON.parse(await readFile(documentPath, 'utf8'));
  delete doc.paths['/api/v1/health'].get.responses['200'].description;  // required by 3.1
  const res = await new Validator().validate(doc);
  assert.equal(res.valid, false);
});
