// Saved models in IndexedDB, shared by every page of the app.
//
// Safety rules (issue 8, "data safety"):
// - A save writes the whole record in ONE readwrite transaction with one `put`: IndexedDB
//   commits a transaction entirely or not at all, so a crash, a closed tab or a reload mid-save
//   leaves either the previous state or the new record, never half of one.
// - Each record carries the SHA-256 of its JSON text. A record whose shape, checksum or document
//   header is wrong is moved (in one transaction) to the `quarantine` store and reported by
//   `listModels`; it is never silently dropped, and the other models still load.
// - Every save gets a fresh random id, so two tabs saving at once write two records and both
//   survive; renames read and write inside one transaction.
// - Every change is announced on the BroadcastChannel 'lipsurf-models' (other tabs) and to this
//   page's own listeners.
//
// The store checks a document's header only (format, version, name): the pages validate a
// document through the WASM facade (`Model.from_json`) before saving it.

import { committed, databaseOpener, requested } from './idb.ts';

export interface StoredModel {
  id: string;
  name: string;
  savedAt_ms: number;
  json: string;
}

export interface QuarantinedModel {
  id: string;
  name: string | null;
  reason: string;
}

/** The record as stored: the model plus the checksum of its text. */
interface ModelRecord extends StoredModel {
  sha256: string;
}

interface QuarantineRecord {
  id: string;
  name: string | null;
  reason: string;
  quarantinedAt_ms: number;
  /** Whatever was stored, kept so nothing the user saved is lost. */
  raw: unknown;
}

const DB_NAME = 'lipsurf';
const MODELS = 'models';
const QUARANTINE = 'quarantine';
const CHANNEL = 'lipsurf-models';
/** The only model format and version this app writes and reads. */
export const MODEL_FORMAT = 'lipsurf-model';
export const MODEL_VERSION = 1;
/** Longest model name kept (longer names are cut). */
export const MAX_NAME_CHARS = 120;

const db = databaseOpener(DB_NAME, [MODELS, QUARANTINE]);

const promised = requested;
const done = (tx: IDBTransaction) => committed(tx, 'the save');

async function sha256Hex(text: string): Promise<string> {
  const digest = await crypto.subtle.digest('SHA-256', new TextEncoder().encode(text));
  return Array.from(new Uint8Array(digest), (b) => b.toString(16).padStart(2, '0')).join('');
}

function cleanName(name: string): string {
  const trimmed = name.replace(/\s+/g, ' ').trim();
  return (trimmed || 'Untitled model').slice(0, MAX_NAME_CHARS);
}

/**
 * The header problem of a model document, or null when the header is sound. Only the header:
 * the full validation is the facade's.
 */
export function documentHeaderProblem(json: string): string | null {
  let doc: unknown;
  try {
    doc = JSON.parse(json);
  } catch (e) {
    // Tools that write NaN or Infinity produce text JSON cannot hold; say so plainly.
    if (/[:,[]\s*-?(NaN|Infinity)\b/.test(json)) {
      return 'the model text is not valid JSON: NaN and Infinity are not numbers in JSON; every number in a model must be finite';
    }
    return `the model text is not valid JSON (${(e as Error).message})`;
  }
  if (typeof doc !== 'object' || doc === null || Array.isArray(doc)) return 'the model text is not a JSON object';
  const d = doc as Record<string, unknown>;
  if (d.format !== MODEL_FORMAT) return `not a lipsurf model (format is ${JSON.stringify(d.format ?? null)})`;
  if (typeof d.version !== 'number') return 'the model has no version number';
  if (d.version > MODEL_VERSION) return `made by a newer lipsurf (version ${d.version}); this one reads version ${MODEL_VERSION}`;
  if (d.version !== MODEL_VERSION) return `unknown model version ${d.version}`;
  if (typeof d.name !== 'string') return 'the model has no name';
  return null;
}

/** Why a stored value is not a sound record, or null. */
async function recordProblem(value: unknown): Promise<string | null> {
  if (typeof value !== 'object' || value === null) return 'the stored entry is not a record';
  const r = value as Partial<ModelRecord>;
  if (typeof r.id !== 'string' || typeof r.name !== 'string' || typeof r.json !== 'string') {
    return 'the stored record is missing its id, name or model text';
  }
  if (typeof r.savedAt_ms !== 'number' || !Number.isFinite(r.savedAt_ms)) return 'the stored record has no save time';
  if (typeof r.sha256 !== 'string') return 'the stored record has no checksum';
  if ((await sha256Hex(r.json)) !== r.sha256) return 'the stored model text does not match its checksum (damaged)';
  return documentHeaderProblem(r.json);
}

// --- change notices ---------------------------------------------------------------------

const localListeners = new Set<() => void>();
let channel: BroadcastChannel | null = null;

function ensureChannel(): BroadcastChannel | null {
  if (channel || typeof BroadcastChannel === 'undefined') return channel;
  channel = new BroadcastChannel(CHANNEL);
  channel.onmessage = () => {
    for (const l of localListeners) l();
  };
  return channel;
}

function announce(): void {
  ensureChannel()?.postMessage({ type: 'models-changed', at_ms: Date.now() });
  for (const l of localListeners) l();
}

/** Calls `listener` after any change to the saved models, in this tab or another; returns an unsubscribe. */
export function onModelsChanged(listener: () => void): () => void {
  ensureChannel();
  localListeners.add(listener);
  return () => {
    localListeners.delete(listener);
  };
}

// --- reads --------------------------------------------------------------------------------

function publicOf(r: ModelRecord): StoredModel {
  return { id: r.id, name: r.name, savedAt_ms: r.savedAt_ms, json: r.json };
}

function nameGuess(value: unknown): string | null {
  if (typeof value === 'object' && value !== null && typeof (value as { name?: unknown }).name === 'string') {
    return (value as { name: string }).name;
  }
  return null;
}

/** Moves the damaged entries to the quarantine store, each in one transaction with its removal. */
async function quarantine(d: IDBDatabase, bad: { key: IDBValidKey; raw: unknown; reason: string }[]): Promise<void> {
  if (bad.length === 0) return;
  const tx = d.transaction([MODELS, QUARANTINE], 'readwrite');
  const models = tx.objectStore(MODELS);
  const q = tx.objectStore(QUARANTINE);
  for (const b of bad) {
    const record: QuarantineRecord = {
      id: typeof b.key === 'string' ? b.key : JSON.stringify(b.key),
      name: nameGuess(b.raw),
      reason: b.reason,
      quarantinedAt_ms: Date.now(),
      raw: b.raw,
    };
    q.put(record);
    models.delete(b.key);
  }
  await done(tx);
  announce();
}

/**
 * Every saved model (newest first) and every quarantined entry. Damaged records found on the
 * way are quarantined now and appear in `quarantined`.
 */
export async function listModels(): Promise<{ models: StoredModel[]; quarantined: QuarantinedModel[] }> {
  const d = await db();
  const tx = d.transaction(MODELS, 'readonly');
  const store = tx.objectStore(MODELS);
  const [keys, values] = await Promise.all([promised(store.getAllKeys()), promised(store.getAll())]);
  const models: StoredModel[] = [];
  const bad: { key: IDBValidKey; raw: unknown; reason: string }[] = [];
  for (let i = 0; i < values.length; i++) {
    const value: unknown = values[i];
    const key = keys[i] as IDBValidKey;
    const problem = await recordProblem(value);
    if (problem === null) models.push(publicOf(value as ModelRecord));
    else bad.push({ key, raw: value, reason: problem });
  }
  await quarantine(d, bad);
  const qtx = d.transaction(QUARANTINE, 'readonly');
  const qs = (await promised(qtx.objectStore(QUARANTINE).getAll())) as QuarantineRecord[];
  models.sort((a, b) => b.savedAt_ms - a.savedAt_ms || a.id.localeCompare(b.id));
  return {
    models,
    quarantined: qs.map((q) => ({ id: q.id, name: q.name, reason: q.reason })),
  };
}

/** One saved model, or null (a damaged record is quarantined and reads as null). */
export async function getModel(id: string): Promise<StoredModel | null> {
  const d = await db();
  const value: unknown = await promised(d.transaction(MODELS, 'readonly').objectStore(MODELS).get(id));
  if (value === undefined) return null;
  const problem = await recordProblem(value);
  if (problem !== null) {
    await quarantine(d, [{ key: id, raw: value, reason: problem }]);
    return null;
  }
  return publicOf(value as ModelRecord);
}

// --- writes -------------------------------------------------------------------------------

/** The document with its `name` field set to `name` (other fields keep their order). */
function renamedDocument(json: string, name: string): string {
  const doc = JSON.parse(json) as Record<string, unknown>;
  doc.name = name;
  return JSON.stringify(doc, null, 2);
}

/**
 * Saves a model document (already validated by the facade) under `name` as a new record, in
 * one transaction. The document's own `name` is set to `name`. Resolves once committed.
 */
export async function saveModel(name: string, json: string): Promise<StoredModel> {
  const problem = documentHeaderProblem(json);
  if (problem !== null) throw new Error(problem);
  const clean = cleanName(name);
  const text = renamedDocument(json, clean);
  const record: ModelRecord = {
    id: crypto.randomUUID(),
    name: clean,
    savedAt_ms: Date.now(),
    json: text,
    sha256: await sha256Hex(text),
  };
  const d = await db();
  const tx = d.transaction(MODELS, 'readwrite', { durability: 'strict' });
  tx.objectStore(MODELS).add(record);
  await done(tx);
  announce();
  return publicOf(record);
}

/** Renames a saved model (record and document) in one transaction. */
export async function renameModel(id: string, name: string): Promise<StoredModel> {
  const current = await getModel(id);
  if (!current) throw new Error('that model is no longer saved');
  const clean = cleanName(name);
  const text = renamedDocument(current.json, clean);
  const sha256 = await sha256Hex(text);
  const d = await db();
  const tx = d.transaction(MODELS, 'readwrite', { durability: 'strict' });
  const store = tx.objectStore(MODELS);
  let updated: ModelRecord | null = null;
  // Re-read inside the write transaction so a rename never resurrects a model deleted meanwhile.
  store.get(id).onsuccess = (event) => {
    const stored = (event.target as IDBRequest<ModelRecord | undefined>).result;
    if (!stored) return;
    updated = { ...stored, name: clean, json: text, sha256 };
    store.put(updated);
  };
  await done(tx);
  if (!updated) throw new Error('that model is no longer saved');
  announce();
  return publicOf(updated);
}

/** Deletes a saved model. */
export async function deleteModel(id: string): Promise<void> {
  const d = await db();
  const tx = d.transaction(MODELS, 'readwrite');
  tx.objectStore(MODELS).delete(id);
  await done(tx);
  announce();
}

/** Deletes a quarantined entry (after the user has seen the report). */
export async function discardQuarantined(id: string): Promise<void> {
  const d = await db();
  const tx = d.transaction(QUARANTINE, 'readwrite');
  tx.objectStore(QUARANTINE).delete(id);
  await done(tx);
  announce();
}
