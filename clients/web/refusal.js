// refusal.js — where the Build view shows a failed request: a refused photo
// pair (a 422 problem+json with `refusal` and `view`, see /openapi.json) goes
// on the photo it is about, a refusal of the pair (view null) under both
// photos; every failure also goes in the status line. Pure: no DOM here.

/**
 * `{ front, profile, status }` for an error of step `what` (e.g. 'build
 * failed'): the text for each photo's banner (null: none) and the status line.
 */
export function placeFailure(error, what) {
  const problem = error?.problem;
  const text = problem?.detail || error?.message || String(error);
  const status = `${what}: ${text}`;
  if (!problem?.refusal) return { front: null, profile: null, status };
  const on = (view) => (problem.view === view || !problem.view ? text : null);
  return { front: on('front'), profile: on('profile'), status };
}
