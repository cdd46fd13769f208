// Task recordings read back with a real MCAP reader (@mcap/core, the library Foxglove Studio is built on):
// a stack with recording on (tools/stack.sh, EXS2D_ORCHESTRATOR_RECORDING_ENABLED=true) runs one simulated
// task; GetTaskRecording streams the file; McapStreamReader parses it with CRC validation (its zstd chunks
// decompressed by fzstd), McapIndexedReader reads it again through the summary's chunk and message
// indexes, as Foxglove seeks in a file, and the protobuf schemas it carries (FileDescriptorSets) decode the
// messages -- which is all Foxglove needs to replay it.
//
// Run by ctest (clients.node); by hand: EXS2D_BINARY_DIR=build node --test clients/node/test/recording.test.js
'use strict';

const assert = require('node:assert/strict');
const { execFileSync } = require('node:child_process');
const fs = require('node:fs');
const os = require('node:os');
const path = require('node:path');
const { after, before, describe: suite, test } = require('node:test');

const { McapIndexedReader, McapStreamReader } = require('@mcap/core');
const fzstd = require('fzstd');
const protobuf = require('protobufjs');
require('protobufjs/ext/descriptor');

const { Client, grpc } = require('../src/client');

const SOURCE = process.env.EXS2D_SOURCE_DIR || path.resolve(__dirname, '..', '..', '..');
const BINARY = process.env.EXS2D_BINARY_DIR || path.join(SOURCE, 'build');
const STACK = path.join(SOURCE, 'tools', 'stack.sh');
const EPISODE = { family: 'blocks-in-bowls', seed: '3', split: 'TASK_SPLIT_EVAL' };

async function collect(iterable) {
  const items = [];
  for await (const item of iterable) items.push(item);
  return items;
}

function fetchRecording(client, taskId) {
  return new Promise((resolve, reject) => {
    const chunks = [];
    const call = client.stub.GetTaskRecording({ taskId }, client.metadata(), { deadline: client.deadline(60) });
    call.on('data', (chunk) => chunks.push(chunk));
    call.on('error', reject);
    call.on('end', () => resolve(chunks));
  });
}

// zstd chunks (the orchestrator's default), decompressed by a zstd implementation independent of ours.
const decompressHandlers = {
  zstd: (buffer, size) => {
    const out = fzstd.decompress(buffer);
    assert.equal(BigInt(out.length), size, 'a chunk decompresses to its uncompressed size');
    return out;
  },
};

// Every record of an MCAP file, CRCs checked; the records inside chunks are returned in their place.
function readRecords(bytes) {
  const reader = new McapStreamReader({ validateCrcs: true, decompressHandlers });
  reader.append(bytes);
  const records = [];
  for (let record; (record = reader.nextRecord());) records.push(record);
  assert.ok(reader.done(), 'the reader consumed the whole file');
  return records;
}

// The message type `name` from a protobuf schema record (a serialized FileDescriptorSet).
function messageType(schema) {
  const descriptorSet = protobuf.descriptor.FileDescriptorSet.decode(schema.data);
  return protobuf.Root.fromDescriptor(descriptorSet).lookupType(schema.name);
}

suite('task recordings', { timeout: 400000 }, () => {
  let runDir;
  let client;
  let events;
  let file;
  let records;

  before(async () => {
    runDir = fs.mkdtempSync(path.join(os.tmpdir(), 'exs2d-node-recording-'));
    execFileSync(STACK, ['start', BINARY, runDir, '--grounding-replicas', '1', '--timeout', '90'], {
      env: {
        ...process.env,
        EXS2D_ORCHESTRATOR_RECORDING_ENABLED: 'true',
        EXS2D_ORCHESTRATOR_RECORDING_DIR: path.join(runDir, 'recordings'),
      },
      stdio: ['ignore', 'inherit', 'inherit'],
      timeout: 150000,
    });
    const env = Object.fromEntries(fs.readFileSync(path.join(runDir, 'addresses.env'), 'utf8').split('\n')
      .filter((l) => l.includes('=') && !l.startsWith('#')).map((l) => [l.slice(0, l.indexOf('=')), l.slice(l.indexOf('=') + 1)]));
    client = new Client(env.EXS2D_ADDRESS);
    events = await collect(client.execute({ simEpisode: EPISODE, options: { mode: 'EXECUTION_MODE_DUAL' } },
      { timeoutS: 240 }));
    const chunks = await fetchRecording(client, events[0].taskId);
    assert.ok(chunks.length >= 1);
    let expected = 0;
    for (const chunk of chunks) {
      assert.equal(Number(chunk.offset), expected, 'chunks arrive in file order');
      expected += chunk.data.length;
    }
    assert.equal(expected, Number(chunks[0].totalBytes));
    file = Buffer.concat(chunks.map((c) => c.data));
    records = readRecords(file);
  });

  after(() => {
    if (client) client.close();
    if (runDir) execFileSync(STACK, ['stop', runDir], { stdio: 'inherit', timeout: 60000 });
  });

  test('the task succeeded', () => {
    assert.equal(events[events.length - 1].event, 'finished');
    assert.equal(events[events.length - 1].finished.status, 'TASK_STATUS_SUCCEEDED');
  });

  test('the file is a valid MCAP with a header, a summary and a footer', () => {
    assert.equal(records[0].type, 'Header');
    assert.equal(records[records.length - 1].type, 'Footer');
    assert.ok(records.some((r) => r.type === 'DataEnd'));
    const statistics = records.find((r) => r.type === 'Statistics');
    assert.ok(statistics);
    assert.equal(Number(statistics.messageCount), records.filter((r) => r.type === 'Message').length);
  });

  test('the file is chunked and zstd-compressed, and its indexes find every message by time', async () => {
    const chunkRecords = new McapStreamReader({ validateCrcs: true, includeChunks: true, decompressHandlers });
    chunkRecords.append(file);
    const chunks = [];
    for (let record; (record = chunkRecords.nextRecord());) if (record.type === 'Chunk') chunks.push(record);
    assert.ok(chunks.length >= 1);
    assert.ok(chunks.every((c) => c.compression === 'zstd'));
    const stored = chunks.reduce((n, c) => n + c.records.length, 0);
    const raw = chunks.reduce((n, c) => n + Number(c.uncompressedSize), 0);
    assert.ok(stored * 2 < raw, `zstd at least halves the records (${stored} of ${raw} bytes)`);

    const indexed = await McapIndexedReader.Initialize({
      readable: {
        size: async () => BigInt(file.length),
        read: async (offset, length) => file.subarray(Number(offset), Number(offset + length)),
      },
      decompressHandlers,
    });
    assert.equal(indexed.chunkIndexes.length, chunks.length);
    const streamed = records.filter((r) => r.type === 'Message');
    const read = [];
    for await (const message of indexed.readMessages()) read.push(message);
    assert.equal(read.length, streamed.length, 'the indexes reach every message');
    for (let i = 1; i < read.length; ++i) assert.ok(read[i].logTime >= read[i - 1].logTime, 'in log-time order');
    const eventsChannel = [...indexed.channelsById.values()].find((c) => c.topic === '/events');
    let eventCount = 0;
    for await (const message of indexed.readMessages({ topics: ['/events'] })) {
      assert.equal(message.channelId, eventsChannel.id);
      ++eventCount;
    }
    assert.equal(eventCount, events.length);
  });

  test('every topic the cell replays is there, with protobuf schemas', () => {
    const schemas = new Map(records.filter((r) => r.type === 'Schema').map((r) => [r.id, r]));
    const topics = new Map();
    for (const channel of records.filter((r) => r.type === 'Channel')) {
      assert.equal(channel.messageEncoding, 'protobuf');
      assert.equal(schemas.get(channel.schemaId).encoding, 'protobuf');
      topics.set(channel.topic, schemas.get(channel.schemaId).name);
    }
    assert.deepEqual(Object.fromEntries(topics), {
      '/events': 'exs2d.orchestrator.v1.TaskEvent',
      '/observation': 'exs2d.common.v1.Observation',
      '/camera/color': 'foxglove.CompressedImage',
      '/camera/depth': 'foxglove.RawImage',
      '/scene': 'exs2d.common.v1.SceneDescription',
      '/subtasks': 'exs2d.common.v1.SubtaskDag',
      '/grounded_action': 'exs2d.grounding.v1.GroundSubtaskResponse',
      '/round/planned': 'exs2d.coordination.v1.PlanRoundResponse',
      '/round/executed': 'exs2d.arm.v1.ExecuteRoundResponse',
    });
  });

  test('the embedded schemas decode the messages: the same events the stream delivered', () => {
    const schemas = new Map(records.filter((r) => r.type === 'Schema').map((r) => [r.id, r]));
    const channels = new Map(records.filter((r) => r.type === 'Channel').map((r) => [r.id, r]));
    const decoders = new Map();
    const byTopic = {};
    let lastTime = 0n;
    for (const message of records.filter((r) => r.type === 'Message')) {
      const channel = channels.get(message.channelId);
      if (!decoders.has(channel.id)) decoders.set(channel.id, messageType(schemas.get(channel.schemaId)));
      (byTopic[channel.topic] ||= []).push(decoders.get(channel.id).decode(message.data));
      if (channel.topic === '/events') {
        assert.ok(message.logTime >= lastTime, 'events in time order');
        lastTime = message.logTime;
      }
    }
    assert.deepEqual(byTopic['/events'].map((e) => Number(e.sequence)), events.map((e) => Number(e.sequence)));
    // Decoded with the file's own descriptors, fields keep their .proto names.
    assert.equal(byTopic['/events'][0].task_id, events[0].taskId);
    // Colour is stored once, as a lossless PNG for Foxglove's image panel; /observation keeps the metadata.
    const frame = byTopic['/camera/color'][0];
    assert.equal(frame.format, 'png');
    assert.deepEqual([...frame.data.subarray(0, 8)], [0x89, 0x50, 0x4e, 0x47, 0x0d, 0x0a, 0x1a, 0x0a]);
    const depth = byTopic['/camera/depth'][0];
    assert.equal(depth.encoding, '32FC1');
    assert.equal(depth.data.length, depth.step * depth.height);
    const observation = byTopic['/observation'][0];
    assert.equal(observation.color.width, depth.width);
    assert.equal(observation.color.data.length, 0);
    const rounds = events.filter((e) => e.event === 'roundExecuted').length;
    assert.ok(byTopic['/round/planned'].length >= rounds);
    assert.ok(byTopic['/round/executed'].some((r) => r.result), 'an executed round result with the arm states');
    assert.ok(byTopic['/subtasks'][0].subtasks.length > 0);
  });

  test('an unknown task has no recording: NOT_FOUND', async () => {
    await assert.rejects(fetchRecording(client, 't-does-not-exist'), (error) => error.code === grpc.status.NOT_FOUND);
  });
});
