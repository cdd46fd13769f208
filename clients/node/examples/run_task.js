#!/usr/bin/env node
// Runs one task on an ExS2D orchestrator and prints its events as they arrive.
//
//   tools/stack.sh start build /tmp/exs2d-run && set -a && . /tmp/exs2d-run/addresses.env && set +a
//   node clients/node/examples/run_task.js --family=blocks-in-bowls --seed=7
//   node clients/node/examples/run_task.js --instruction="put the red block in the red bowl" --sequential
//
// Options: --address=host:port (default $EXS2D_ADDRESS), --family, --seed, --split=train|eval, --instruction, --sequential,
// --max-rounds=N, --token-file=F, --tls-ca=F [--tls-cert=F --tls-key=F], --no-episode (hardware cell).
// Exit status: 0 when the task SUCCEEDED, 1 when it ended otherwise, 2 on an RPC error.
'use strict';

const { parseArgs } = require('node:util');
const { Client, describe } = require('../src/client');

async function main() {
  const { values } = parseArgs({
    options: {
      address: { type: 'string', default: process.env.EXS2D_ADDRESS || '127.0.0.1:50050' },
      family: { type: 'string', default: 'blocks-in-bowls' },
      seed: { type: 'string', default: '1' },
      split: { type: 'string', default: 'train' },
      instruction: { type: 'string', default: '' },
      sequential: { type: 'boolean', default: false },
      'no-episode': { type: 'boolean', default: false },
      'max-rounds': { type: 'string', default: '0' },
      'timeout-s': { type: 'string', default: '600' },
      'token-file': { type: 'string' },
      'tls-ca': { type: 'string' },
      'tls-cert': { type: 'string' },
      'tls-key': { type: 'string' },
    },
  });
  const client = new Client(values.address, {
    tokenFile: values['token-file'],
    caFile: values['tls-ca'],
    certFile: values['tls-cert'],
    keyFile: values['tls-key'],
  });
  const request = {
    instruction: values.instruction,
    options: {
      maxRounds: Number(values['max-rounds']),
      mode: values.sequential ? 'EXECUTION_MODE_SEQUENTIAL' : 'EXECUTION_MODE_DUAL',
    },
  };
  if (!values['no-episode']) request.simEpisode = { family: values.family, seed: values.seed, split: `TASK_SPLIT_${values.split.toUpperCase()}` };
  let final = null;
  try {
    for await (const event of client.execute(request, { timeoutS: Number(values['timeout-s']) })) {
      console.log(describe(event));
      if (event.event === 'finished') final = event.finished;
    }
  } catch (error) {
    console.error(`error: ${error.code}: ${error.details || error.message}`);
    return 2;
  } finally {
    client.close();
  }
  return final && final.status === 'TASK_STATUS_SUCCEEDED' ? 0 : 1;
}

main().then((code) => process.exit(code));
