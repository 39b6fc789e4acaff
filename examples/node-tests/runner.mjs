// The one line that lets these tests run under both runners: `node --test` (node:test)
// and vitest, which does not run node:test's tests but sets VITEST in its workers.
// Both take test(name, fn) and fail a test whose fn throws, so the tests use this
// test() and node:assert, and nothing else of either runner.
export const { test } = process.env.VITEST ? await import('vitest') : await import('node:test');
