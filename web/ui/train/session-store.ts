// The Train page's session: every take's samples in IndexedDB, so a reload (or a browser
// restarted between takes) keeps the session. One take is one record in one transaction.

export interface SessionTake {
  id: string;
  sound: string;
  source: string;
  sampleRateHz: number;
  samples: Float32Array;
  savedAt_ms: number;
}

const DB_NAME = 'lipsurf-train-session';
const STORE = 'takes';

let opened: Promise<IDBDatabase> | null = null;

function db(): Promise<IDBDatabase> {
  opened ??= new Promise<IDBDatabase>((resolve, reject) => {
    const request = indexedDB.open(DB_NAME, 1);
    request.onupgradeneeded = () => {
      request.result.createObjectStore(STORE, { keyPath: 'id' });
    };
    request.onsuccess = () => resolve(request.result);
    request.onerror = () => reject(request.error ?? new Error('IndexedDB could not be opened'));
  });
  opened.catch(() => {
    opened = null;
  });
  return opened;
}

function run(mode: IDBTransactionMode, work: (store: IDBObjectStore) => void): Promise<void> {
  return db().then(
    (d) =>
      new Promise<void>((resolve, reject) => {
        const tx = d.transaction(STORE, mode);
        work(tx.objectStore(STORE));
        tx.oncomplete = () => resolve();
        tx.onabort = () => reject(tx.error ?? new Error('the session could not be saved'));
      }),
  );
}

export function putTake(take: SessionTake): Promise<void> {
  return run('readwrite', (s) => s.put(take));
}

export function deleteTake(id: string): Promise<void> {
  return run('readwrite', (s) => s.delete(id));
}

export function clearTakes(): Promise<void> {
  return run('readwrite', (s) => s.clear());
}

/** The session's takes in the order they were recorded (damaged entries are skipped and counted). */
export async function allTakes(): Promise<{ takes: SessionTake[]; damaged: number }> {
  let values: unknown[] = [];
  await run('readonly', (s) => {
    const r = s.getAll();
    r.onsuccess = () => (values = r.result as unknown[]);
  });
  const takes: SessionTake[] = [];
  let damaged = 0;
  for (const v of values) {
    const t = v as Partial<SessionTake>;
    const ok =
      typeof t.id === 'string' &&
      typeof t.sound === 'string' &&
      typeof t.source === 'string' &&
      typeof t.sampleRateHz === 'number' &&
      typeof t.savedAt_ms === 'number' &&
      t.samples instanceof Float32Array;
    if (ok) takes.push(t as SessionTake);
    else damaged++;
  }
  takes.sort((a, b) => a.savedAt_ms - b.savedAt_ms || a.id.localeCompare(b.id));
  return { takes, damaged };
}
