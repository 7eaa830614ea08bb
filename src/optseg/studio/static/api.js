// Talking to the studio's JSON API. `persist` keeps trying until the server answers, so an action the
// page shows as saved is one the server has committed — through a restart of the server included.

const listeners = [];
export function onConnection(fn) { listeners.push(fn); }
function connected(flag) { for (const fn of listeners) fn(flag); }

const sleep = (ms) => new Promise((resolve) => setTimeout(resolve, ms));

export async function request(method, path, body) {
  const options = { method, headers: {}, cache: "no-store" };
  if (body !== undefined) {
    options.headers["Content-Type"] = "application/json";
    options.body = JSON.stringify(body);
  }
  const response = await fetch(path, options);
  let data = null;
  try { data = await response.json(); } catch { data = null; }
  return { status: response.status, data };
}

// A 2xx–4xx answer is final (4xx carries the server's reason); a network error or a 5xx is retried.
export async function persist(method, path, body) {
  let delay = 200;
  for (;;) {
    try {
      const answer = await request(method, path, body);
      if (answer.status < 500) { connected(true); return answer; }
    } catch { /* server unreachable: retry below */ }
    connected(false);
    await sleep(delay);
    delay = Math.min(delay * 2, 2000);
  }
}
