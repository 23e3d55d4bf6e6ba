// The few IndexedDB steps the stores share: open a database (creating its stores on first use),
// keep it open between calls, and wait for a request or a transaction.

/** Opens `name`, creating the `stores` (keyPath 'id') when the database is new. */
function openDatabase(name: string, stores: string[]): Promise<IDBDatabase> {
  return new Promise<IDBDatabase>((resolve, reject) => {
    if (typeof indexedDB === 'undefined') {
      reject(new Error('this browser offers no IndexedDB, so nothing can be saved'));
      return;
    }
    const request = indexedDB.open(name, 1);
    request.onupgradeneeded = () => {
      const d = request.result;
      for (const s of stores) if (!d.objectStoreNames.contains(s)) d.createObjectStore(s, { keyPath: 'id' });
    };
    request.onsuccess = () => resolve(request.result);
    request.onerror = () => reject(request.error ?? new Error('IndexedDB could not be opened'));
    request.onblocked = () => reject(new Error('IndexedDB is blocked by another tab of this app'));
  });
}

/**
 * A cached opener for `name`: the first call opens the database, later calls reuse it. A failed
 * open is forgotten so the next call tries again, and when another tab upgrades the schema the
 * connection is closed (letting it) and reopened on next use.
 */
export function databaseOpener(name: string, stores: string[]): () => Promise<IDBDatabase> {
  let opened: Promise<IDBDatabase> | null = null;
  return () => {
    opened ??= openDatabase(name, stores).then((d) => {
      d.onversionchange = () => {
        d.close();
        opened = null;
      };
      return d;
    });
    opened.catch(() => {
      opened = null;
    });
    return opened;
  };
}

/** Resolves with a request's result. */
export function requested<T>(request: IDBRequest<T>): Promise<T> {
  return new Promise((resolve, reject) => {
    request.onsuccess = () => resolve(request.result);
    request.onerror = () => reject(request.error ?? new Error('IndexedDB request failed'));
  });
}

/** Resolves when the transaction has committed; rejects when it aborts (nothing of it was written). */
export function committed(tx: IDBTransaction, what = 'the change'): Promise<void> {
  return new Promise((resolve, reject) => {
    tx.oncomplete = () => resolve();
    tx.onabort = () => reject(tx.error ?? new Error(`${what} was interrupted; nothing was written`));
  });
}
