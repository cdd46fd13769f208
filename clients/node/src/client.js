// ExS2D public API (exs2d.orchestrator.v1.OrchestratorService) from Node.js, on @grpc/grpc-js with the protos
// loaded from proto/ at run time by @grpc/proto-loader (no generated code).
//
//   const { Client } = require('@exs2d/client');
//   const client = new Client('127.0.0.1:50050', { token: '...' });
//   for await (const event of client.execute({ simEpisode: { family: 'blocks-in-bowls', seed: 7 } })) {
//     console.log(describe(event));
//   }
//
// Behaviour (same as the Python client, clients/python):
//   - execute() and watch() end with the TaskFinished event (the stream's closing status is not surfaced once
//     that event has arrived).
//   - execute() yields TaskEvents (taskId + sequence). Every call carries a clientRequestId (a fresh UUID
//     unless given), so the server never starts a task twice; if the stream breaks with UNAVAILABLE after the
//     task was accepted, execute() resumes with WatchTask(taskId, afterSequence = last seen) so the caller sees
//     each event once, in order.
//   - The channel retries UNAVAILABLE for every method (service config retryPolicy); ExecuteTask is safe to
//     retry because of the clientRequestId.
//   - Bearer token on every call (`authorization: Bearer <token>`); TLS with a CA file, optional client
//     certificate for mutual TLS.
//   - Errors are grpc-js ServiceErrors with .code (grpc.status) and .details.
// Field names are lowerCamelCase (proto-loader's keepCase: false); enums are strings; 64-bit integers are
// strings (longs: String); every field is present with its default (defaults: true).
'use strict';

const crypto = require('node:crypto');
const fs = require('node:fs');
const path = require('node:path');

const grpc = require('@grpc/grpc-js');
const protoLoader = require('@grpc/proto-loader');

const SERVICE = 'exs2d.orchestrator.v1.OrchestratorService';
const METHODS = ['ExecuteTask', 'WatchTask', 'GetTask', 'ListTasks', 'CancelTask'];

function protoDir() {
  return process.env.EXS2D_PROTO_DIR || path.resolve(__dirname, '..', '..', '..', 'proto');
}

let cachedPackage = null;

// Loads every .proto under proto/exs2d once per process.
function loadPackage() {
  if (cachedPackage) return cachedPackage;
  const root = protoDir();
  const files = [];
  const walk = (dir) => {
    for (const entry of fs.readdirSync(dir, { withFileTypes: true })) {
      const full = path.join(dir, entry.name);
      if (entry.isDirectory()) walk(full);
      else if (entry.name.endsWith('.proto')) files.push(path.relative(root, full));
    }
  };
  walk(path.join(root, 'exs2d'));
  if (files.length === 0) throw new Error(`no .proto files under ${root}/exs2d (set EXS2D_PROTO_DIR)`);
  const definition = protoLoader.loadSync(files.sort(), {
    includeDirs: [root],
    keepCase: false,
    longs: String,
    enums: String,
    defaults: true,
    oneofs: true,
  });
  cachedPackage = grpc.loadPackageDefinition(definition);
  return cachedPackage;
}

function serviceConfig() {
  return {
    loadBalancingConfig: [{ round_robin: {} }],
    methodConfig: [
      {
        name: METHODS.map((method) => ({ service: SERVICE, method })),
        retryPolicy: {
          maxAttempts: 4,
          initialBackoff: '0.1s',
          maxBackoff: '2s',
          backoffMultiplier: 2,
          retryableStatusCodes: ['UNAVAILABLE'],
        },
      },
    ],
  };
}

function readToken(file) {
  for (const line of fs.readFileSync(file, 'utf8').split('\n')) {
    const token = line.trim();
    if (token && !token.startsWith('#')) return token;
  }
  throw new Error(`tokenFile ${file} holds no token`);
}

class Client {
  // options: { token, tokenFile, tls, caFile, certFile, keyFile, serverName, timeoutS (unary, default 30),
  //            resumeAttempts (default 5) }
  constructor(address, options = {}) {
    if (!address) throw new Error('address is required (host:port)');
    if (options.token && options.tokenFile) throw new Error('give token or tokenFile, not both');
    if (Boolean(options.certFile) !== Boolean(options.keyFile)) {
      throw new Error('certFile and keyFile go together');
    }
    this.token = options.tokenFile ? readToken(options.tokenFile) : options.token || '';
    this.timeoutS = options.timeoutS ?? 30;
    this.resumeAttempts = options.resumeAttempts ?? 5;
    const useTls = options.tls || options.caFile || options.certFile;
    const credentials = useTls
      ? grpc.credentials.createSsl(
          options.caFile ? fs.readFileSync(options.caFile) : null,
          options.keyFile ? fs.readFileSync(options.keyFile) : null,
          options.certFile ? fs.readFileSync(options.certFile) : null)
      : grpc.credentials.createInsecure();
    const channelOptions = {
      'grpc.service_config': JSON.stringify(serviceConfig()),
      'grpc.enable_retries': 1,
      'grpc.max_receive_message_length': 64 * 1024 * 1024,
    };
    if (options.serverName) channelOptions['grpc.ssl_target_name_override'] = options.serverName;
    const pkg = loadPackage();
    const Service = pkg.exs2d.orchestrator.v1.OrchestratorService;
    this.stub = new Service(address, credentials, channelOptions);
  }

  close() {
    this.stub.close();
  }

  metadata() {
    const metadata = new grpc.Metadata();
    if (this.token) metadata.set('authorization', `Bearer ${this.token}`);
    return metadata;
  }

  deadline(timeoutS) {
    const seconds = timeoutS ?? this.timeoutS;
    return seconds ? new Date(Date.now() + seconds * 1000) : Infinity;
  }

  unary(method, request, timeoutS) {
    return new Promise((resolve, reject) => {
      this.stub[method](request, this.metadata(), { deadline: this.deadline(timeoutS) }, (error, response) =>
        error ? reject(error) : resolve(response));
    });
  }

  // Runs a task and yields its events until it finishes. request: { instruction, cellId, simEpisode,
  // options, clientRequestId }; timeoutS bounds the whole stream (default: unbounded).
  async *execute(request = {}, { timeoutS, resume = true } = {}) {
    const full = { ...request, clientRequestId: request.clientRequestId || crypto.randomUUID() };
    const deadline = timeoutS ? Date.now() + timeoutS * 1000 : null;
    let taskId = null;
    let lastSequence = '0';
    try {
      const call = this.stub.ExecuteTask(full, this.metadata(), { deadline: deadline ? new Date(deadline) : Infinity });
      for await (const response of call) {
        taskId = response.event.taskId;
        lastSequence = response.event.sequence;
        yield response.event;
        if (response.event.event === 'finished') {
          // The finished event ends the task, whatever status the stream closes with.
          call.cancel();
          return;
        }
      }
      return;
    } catch (error) {
      if (!resume || taskId === null || error.code !== grpc.status.UNAVAILABLE) throw error;
    }
    for (let attempt = 1; ; attempt++) {
      try {
        const remaining = deadline ? Math.max(0.001, (deadline - Date.now()) / 1000) : undefined;
        for await (const event of this.watch(taskId, lastSequence, { timeoutS: remaining })) {
          lastSequence = event.sequence;
          yield event;
        }
        return;
      } catch (error) {
        if (error.code !== grpc.status.UNAVAILABLE || attempt >= this.resumeAttempts) throw error;
        await new Promise((r) => setTimeout(r, Math.min(2000, 100 * 2 ** attempt)));
      }
    }
  }

  // Yields the events of a task with sequence > afterSequence, then live ones until it finishes.
  async *watch(taskId, afterSequence = '0', { timeoutS } = {}) {
    const call = this.stub.WatchTask({ taskId, afterSequence: String(afterSequence) }, this.metadata(),
      { deadline: timeoutS ? new Date(Date.now() + timeoutS * 1000) : Infinity });
    for await (const response of call) {
      yield response.event;
      if (response.event.event === 'finished') {
        call.cancel();
        return;
      }
    }
  }

  async get(taskId, { timeoutS } = {}) {
    return (await this.unary('GetTask', { taskId }, timeoutS)).task;
  }

  // One page: { tasks, nextPageToken }. status: a TaskStatus name, e.g. 'TASK_STATUS_SUCCEEDED'.
  async list({ pageSize = 0, pageToken = '', status, timeoutS } = {}) {
    const request = { pageSize, pageToken };
    if (status) request.statusFilter = status;
    const response = await this.unary('ListTasks', request, timeoutS);
    return { tasks: response.tasks, nextPageToken: response.nextPageToken };
  }

  // Every task, newest first, following the page tokens.
  async *listAll({ status, pageSize = 100 } = {}) {
    let pageToken = '';
    do {
      const page = await this.list({ pageSize, pageToken, status });
      yield* page.tasks;
      pageToken = page.nextPageToken;
    } while (pageToken);
  }

  async cancel(taskId, reason = '', { timeoutS } = {}) {
    return (await this.unary('CancelTask', { taskId, reason }, timeoutS)).task;
  }
}

// One human-readable line for a TaskEvent.
function describe(event) {
  const kind = event.event || 'unknown';
  const body = event[kind] || {};
  let detail = '';
  switch (kind) {
    case 'accepted':
      detail = `instruction=${JSON.stringify(body.instruction)} world=${body.worldId || '-'}`;
      break;
    case 'observationCaptured':
      detail = `round=${body.round} ${body.width}x${body.height}`;
      break;
    case 'sceneDescribed':
      detail = `${body.objectCount} objects`;
      break;
    case 'subtasksGenerated':
      detail = `${(body.dag && body.dag.subtasks ? body.dag.subtasks.length : 0)} subtasks by ${body.backend}, ` +
        `lower bound ${body.roundsLowerBound} rounds${body.replanned ? ' (replanned)' : ''}`;
      break;
    case 'roundPlanned':
      detail = `round ${body.round}: ${body.assignments.length} assignment(s)` +
        (body.singleArmFallback ? ` single-arm fallback: ${body.fallbackReason}` : '');
      break;
    case 'roundExecuted':
      detail = `round ${body.round}: ` + body.arms.map((a) => `${a.arm}:${a.subtaskId || 'idle'}`).join(', ');
      break;
    case 'subtaskDone':
      detail = `${body.subtaskId} by ${body.arm} in round ${body.round}`;
      break;
    case 'subtaskRetried':
      detail = `${body.subtaskId} attempt ${body.attempt}: ${body.reason}`;
      break;
    case 'subtaskFailed':
      detail = `${body.subtaskId}: ${body.reason}`;
      break;
    case 'armDropped':
      detail = `${body.arm}: ${body.reason}`;
      break;
    case 'finished': {
      const m = body.metrics || {};
      detail = `${body.status} rounds=${m.rounds} (lower bound ${m.roundsLowerBound}) ` +
        `done=${m.subtasksDone}/${m.subtasksTotal} ${body.statusMessage || ''}`.trim();
      break;
    }
    default:
      break;
  }
  return `[${event.taskId} #${event.sequence}] ${kind} ${detail}`.trimEnd();
}

module.exports = { Client, describe, loadPackage, serviceConfig, grpc };
