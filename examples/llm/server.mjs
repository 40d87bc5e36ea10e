// A local OpenAI-compatible server over one GGUF model, for dynroute's LLM policy: answers
// POST /v1/chat/completions (system and user messages; response_format json_schema is enforced
// as a grammar), GET /v1/models and GET /health on 127.0.0.1. One request at a time, one thread
// (more threads stall generation on 2-core machines, ../shared/models/README.md).
//
//   node server.mjs MODEL.gguf PORT
//
// Prints "dynroute-llm: ready on http://127.0.0.1:PORT/v1" once the model is loaded; stops on
// SIGTERM or SIGINT, printing how many requests it answered.
import http from "node:http";
import path from "node:path";
import { getLlama, LlamaChatSession } from "node-llama-cpp";

const [modelPath, portText] = process.argv.slice(2);
const port = Number(portText);
if (!modelPath || !Number.isInteger(port) || port <= 0 || port > 65535) {
  console.error("usage: node server.mjs MODEL.gguf PORT");
  process.exit(2);
}

const llama = await getLlama({ gpu: false, build: "never" });
const model = await llama.loadModel({ modelPath });
const context = await model.createContext({ threads: 1, contextSize: 2048 });
const sequence = context.getSequence();
const modelName = path.basename(modelPath, ".gguf");
const grammars = new Map();  // by schema text
let answered = 0;
let queue = Promise.resolve();  // one request at a time

// node-llama-cpp's grammar has no integer minimum/maximum: a small range becomes an enum.
function grammarSchema(schema) {
  if (schema === null || typeof schema !== "object") return schema;
  if (Array.isArray(schema)) return schema.map(grammarSchema);
  const out = {};
  for (const [key, value] of Object.entries(schema)) out[key] = grammarSchema(value);
  const { minimum, maximum } = out;
  if (out.type === "integer" && Number.isInteger(minimum) && Number.isInteger(maximum) &&
      maximum >= minimum && maximum - minimum < 256) {
    delete out.minimum;
    delete out.maximum;
    delete out.type;
    out.enum = Array.from({ length: maximum - minimum + 1 }, (_, i) => minimum + i);
  }
  delete out.additionalProperties;
  return out;
}

async function grammarFor(request) {
  const schema = request.response_format?.json_schema?.schema ?? request.json_schema;
  if (!schema) return undefined;
  const key = JSON.stringify(schema);
  if (!grammars.has(key)) grammars.set(key, await llama.createGrammarForJsonSchema(grammarSchema(schema)));
  return grammars.get(key);
}

async function complete(request) {
  const messages = Array.isArray(request.messages) ? request.messages : [];
  const system = messages.filter((m) => m.role === "system").map((m) => m.content).join("\n");
  const user = messages.filter((m) => m.role !== "system").map((m) => m.content).join("\n");
  if (!user) throw Object.assign(new Error("no user message"), { status: 400 });
  const grammar = await grammarFor(request);
  await sequence.clearHistory();
  const session = new LlamaChatSession({ contextSequence: sequence, systemPrompt: system || undefined });
  try {
    const content = await session.prompt(user, {
      grammar,
      maxTokens: Number.isInteger(request.max_tokens) ? request.max_tokens : 256,
      temperature: typeof request.temperature === "number" ? request.temperature : 0,
      seed: Number.isInteger(request.seed) ? request.seed : 42,
    });
    const promptTokens = model.tokenize(system + "\n" + user).length;
    const completionTokens = model.tokenize(content).length;
    answered += 1;
    return {
      id: `chatcmpl-${answered}`,
      object: "chat.completion",
      created: Math.floor(Date.now() / 1000),
      model: request.model ?? modelName,
      choices: [{ index: 0, message: { role: "assistant", content }, finish_reason: "stop" }],
      usage: { prompt_tokens: promptTokens, completion_tokens: completionTokens,
               total_tokens: promptTokens + completionTokens },
    };
  } finally {
    session.dispose();
  }
}

function send(res, status, body) {
  res.writeHead(status, { "Content-Type": "application/json" });
  res.end(JSON.stringify(body));
}

const server = http.createServer((req, res) => {
  if (req.method === "GET" && req.url === "/health") return send(res, 200, { status: "ok" });
  if (req.method === "GET" && req.url === "/v1/models") {
    return send(res, 200, { object: "list", data: [{ id: modelName, object: "model" }] });
  }
  if (req.method !== "POST" || req.url !== "/v1/chat/completions") {
    return send(res, 404, { error: { message: `no route ${req.method} ${req.url}` } });
  }
  let text = "";
  req.on("data", (chunk) => { text += chunk; });
  req.on("end", () => {
    let request;
    try {
      request = JSON.parse(text);
    } catch {
      return send(res, 400, { error: { message: "the body is not JSON" } });
    }
    queue = queue.then(() => complete(request)).then(
      (body) => send(res, 200, body),
      (error) => send(res, error.status ?? 500, { error: { message: String(error.message ?? error) } }));
  });
});

function stop() {
  console.log(`dynroute-llm: stopping after ${answered} requests`);
  server.close();
  process.exit(0);
}
process.on("SIGTERM", stop);
process.on("SIGINT", stop);

server.listen(port, "127.0.0.1", () => {
  console.log(`dynroute-llm: ready on http://127.0.0.1:${port}/v1 (model ${modelName})`);
});
