// Live takes handed from the Live page to the Animate page: the recorded WAV bytes in
// IndexedDB (a database of their own, so the model store's schema never has to change for
// them). One take is one record written in one transaction.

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

function finished(tx: IDBTransaction): Promise<void> {
  return new Promise((resolve, reject) => {
    tx.oncomplete = () => resolve();
    tx.onabort = () => reject(tx.error ?? new Error('the take was not saved'));
  });
}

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
  await finished(tx);
  return record.id;
}

/** The take as a WAV file, or null when there is no take of that id. */
export async function loadTake(id: string): Promise<File | null> {
  const d = await db();
  const tx = d.transaction(STORE, 'readonly');
  const request = tx.objectStore(STORE).get(id);
  const record = await new Promise<TakeRecord | undefined>((resolve, reject) => {
    request.onsuccess = () => resolve(request.result as TakeRecord | undefined);
    request.onerror = () => reject(request.error ?? new Error('the take could not be read'));
  });
  if (!record || !(record.wav instanceof ArrayBuffer)) return null;
  const fileName = /\.wav$/i.test(record.name) ? record.name : `${record.name}.wav`;
  return new File([record.wav], fileName, { type: 'audio/wav', lastModified: record.savedAt_ms });
}
