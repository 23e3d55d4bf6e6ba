// Live takes handed from the Live page to the Animate page: the recorded WAV bytes in
// IndexedDB (a database of their own, so the model store's schema never has to change for
// them). One take is one record written in one transaction.

import { committed, databaseOpener, requested } from './idb.ts';

interface TakeRecord {
  id: string;
  name: string;
  savedAt_ms: number;
  wav: ArrayBuffer;
}

const DB_NAME = 'lipsurf-takes';
const STORE = 'takes';
/** Takes kept; older ones are removed when a new take is saved. */
const KEEP_TAKES = 8;

const db = databaseOpener(DB_NAME, [STORE]);

/** Saves WAV bytes as a take and returns its id. The oldest takes beyond the last few are removed. */
export async function saveTake(wav: ArrayBuffer, name: string): Promise<string> {
  const record: TakeRecord = { id: crypto.randomUUID(), name, savedAt_ms: Date.now(), wav };
  const d = await db();
  const tx = d.transaction(STORE, 'readwrite');
  const store = tx.objectStore(STORE);
  store.put(record);
  const all = store.getAll();
  all.onsuccess = () => {
    const takes = (all.result as TakeRecord[]).sort((a, b) => b.savedAt_ms - a.savedAt_ms);
    for (const old of takes.slice(KEEP_TAKES)) store.delete(old.id);
  };
  await committed(tx, 'saving the take');
  return record.id;
}

/** The take as a WAV file, or null when there is no take of that id. */
export async function loadTake(id: string): Promise<File | null> {
  const d = await db();
  const tx = d.transaction(STORE, 'readonly');
  const record = (await requested(tx.objectStore(STORE).get(id))) as TakeRecord | undefined;
  if (!record || !(record.wav instanceof ArrayBuffer)) return null;
  const fileName = /\.wav$/i.test(record.name) ? record.name : `${record.name}.wav`;
  return new File([record.wav], fileName, { type: 'audio/wav', lastModified: record.savedAt_ms });
}
