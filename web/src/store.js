// The page's state in one place. Read it with get(); change it only with
// dispatch(action), where reduce(state, action) returns the fields that change;
// react to changes with subscribe(listener(state, prev, action)).
export function createStore(reduce, initial) {
  let state = Object.freeze({ ...initial });
  const listeners = new Set();
  return {
    get: () => state,
    dispatch(action) {
      const prev = state;
      state = Object.freeze({ ...state, ...reduce(state, action) });
      for (const listener of listeners) listener(state, prev, action);
    },
    subscribe(listener) {
      listeners.add(listener);
      return () => listeners.delete(listener);
    },
  };
}
