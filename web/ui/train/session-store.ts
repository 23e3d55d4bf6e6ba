// The Train page's session: every take's samples in IndexedDB, so a reload (or a browser
// restarted between takes) keeps the session. One take is one record in one transaction.

import { committed, databaseOpener } from '../idb.ts';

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

const db = databaseOpener(DB_NAME, [STORE]);

async function run(mode: IDBTransactionMode, work: (store: IDBObjectStore) => void): Promise<void> {
  const tx = (await db()).transaction(STORE, mode);
  work(tx.objectStore(STORE));
  await committed(tx, 'saving the session');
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
