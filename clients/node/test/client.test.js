// The Node.js client against the real services (tools/stack.sh): stream protocol (one task id, contiguous
// sequence numbers, accepted first and finished last), WatchTask replay, GetTask/ListTasks agreeing with the
// stream, idempotent clientRequestId, NOT_FOUND, and bearer-token auth (the stack's orchestrator requires one).
//
// Run by ctest (clients.node); by hand: EXS2D_BINARY_DIR=build node --test clients/node/test/
'use strict';

const assert = require('node:assert/strict');
const { execFileSync } = require('node:child_process');
const crypto = require('node:crypto');
const fs = require('node:fs');
const os = require('node:os');
const path = require('node:path');
const { after, before, describe: suite, test } = require('node:test');

const { Client, grpc } = require('../src/client');

const SOURCE = process.env.EXS2D_SOURCE_DIR || path.resolve(__dirname, '..', '..', '..');
const BINARY = process.env.EXS2D_BINARY_DIR || path.join(SOURCE, 'build');
const STACK = path.join(SOURCE, 'tools', 'stack.sh');
const TOKEN = 'exs2d-node-client-test-token';
const EPISODE = { family: 'blocks-in-bowls', seed: '5', split: 'TASK_SPLIT_TRAIN' };

async function collect(iterable) {
  const items = [];
  for await (const item of iterable) items.push(item);
  return items;
}

suite('client options', () => {
  test('inconsistent options are rejected before connecting', () => {
    assert.throws(() => new Client(''), /address/);
    assert.throws(() => new Client('127.0.0.1:1', { token: 'a', tokenFile: 'b' }), /not both/);
    assert.throws(() => new Client('127.0.0.1:1', { certFile: 'c.pem' }), /together/);
  });

  test('an unreachable server is UNAVAILABLE', async () => {
    const client = new Client('127.0.0.1:1', { timeoutS: 5 });
    await assert.rejects(client.get('x'), (error) => error.code === grpc.status.UNAVAILABLE);
    client.close();
  });
});

suite('against the stack', { timeout: 400000 }, () => {
  let runDir;
  let address;
  let client;
  let events;
  const requestId = `node-${crypto.randomUUID()}`;

  before(async () => {
    runDir = fs.mkdtempSync(path.join(os.tmpdir(), 'exs2d-node-client-'));
    const tokenFile = path.join(runDir, 'tokens');
    fs.writeFileSync(tokenFile, `# test tokens\n${TOKEN}\n`);
    execFileSync(STACK, ['start', BINARY, runDir, '--grounding-replicas', '2', '--timeout', '90'], {
      env: { ...process.env, EXS2D_ORCHESTRATOR_SERVER_AUTH_TOKEN_FILE: tokenFile },
      stdio: ['ignore', 'inherit', 'inherit'],
      timeout: 150000,
    });
    const env = Object.fromEntries(fs.readFileSync(path.join(runDir, 'addresses.env'), 'utf8').split('\n')
      .filter((l) => l.includes('=') && !l.startsWith('#')).map((l) => [l.slice(0, l.indexOf('=')), l.slice(l.indexOf('=') + 1)]));
    address = env.EXS2D_ADDRESS;
    client = new Client(address, { token: TOKEN });
    events = await collect(client.execute({ simEpisode: EPISODE, options: { maxRounds: 8 }, clientRequestId: requestId },
      { timeoutS: 240 }));
  });

  after(() => {
    if (client) client.close();
    if (runDir) execFileSync(STACK, ['stop', runDir], { stdio: 'inherit', timeout: 60000 });
  });

  test('the stream is one task with contiguous sequence numbers, accepted first, finished last', () => {
    assert.ok(events.length >= 2);
    assert.equal(new Set(events.map((e) => e.taskId)).size, 1);
    assert.ok(events[0].taskId);
    assert.deepEqual(events.map((e) => Number(e.sequence)), events.map((_, i) => i + 1));
    assert.equal(events[0].event, 'accepted');
    assert.equal(events[events.length - 1].event, 'finished');
    assert.equal(events.filter((e) => e.event === 'finished').length, 1);
  });

  test('GetTask agrees with the stream', async () => {
    const task = await client.get(events[0].taskId);
    assert.equal(task.taskId, events[0].taskId);
    assert.equal(task.clientRequestId, requestId);
    assert.equal(task.status, events[events.length - 1].finished.status);
    assert.equal(task.lastSequence, events[events.length - 1].sequence);
  });

  test('WatchTask replays the events after a sequence number', async () => {
    const afterSequence = Math.min(2, events.length - 1);
    const replay = await collect(client.watch(events[0].taskId, afterSequence, { timeoutS: 60 }));
    assert.deepEqual(replay, events.slice(afterSequence));
  });

  test('a repeated clientRequestId attaches to the same task', async () => {
    const again = await collect(client.execute({ simEpisode: EPISODE, options: { maxRounds: 8 }, clientRequestId: requestId },
      { timeoutS: 60 }));
    assert.deepEqual([...new Set(again.map((e) => e.taskId))], [events[0].taskId]);
  });

  test('ListTasks contains the task, once', async () => {
    const ids = await collect((async function* ids() {
      for await (const task of client.listAll({ pageSize: 1 })) yield task.taskId;
    })());
    assert.ok(ids.includes(events[0].taskId));
    assert.equal(new Set(ids).size, ids.length);
  });

  test('an unknown task is NOT_FOUND', async () => {
    await assert.rejects(client.get('no-such-task'), (e) => e.code === grpc.status.NOT_FOUND);
    await assert.rejects(client.cancel('no-such-task'), (e) => e.code === grpc.status.NOT_FOUND);
  });

  test('calls without the right token are UNAUTHENTICATED', async () => {
    for (const token of [undefined, 'wrong-token']) {
      const anonymous = new Client(address, { token });
      await assert.rejects(anonymous.get(events[0].taskId), (e) => e.code === grpc.status.UNAUTHENTICATED);
      anonymous.close();
    }
  });
});
