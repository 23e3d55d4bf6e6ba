// The Train page's saved-models panel: the list (rename, export, delete), damaged records set
// aside, and import by picker or drop. An import is validated by the facade first; a bad or
// newer-version file gives a message and changes nothing.

import {
  deleteModel,
  discardQuarantined,
  listModels,
  onModelsChanged,
  renameModel,
  saveModel,
  type QuarantinedModel,
  type StoredModel,
} from '../model-store.ts';
import type { VoiceClient } from '../voice/client.ts';

function $(id: string): HTMLElement {
  const el = document.getElementById(id);
  if (!el) throw new Error(`#${id} is missing from the page`);
  return el;
}

function button(label: string, accessibleName: string, onClick: () => void): HTMLButtonElement {
  const b = document.createElement('button');
  b.type = 'button';
  b.textContent = label;
  b.setAttribute('aria-label', accessibleName);
  b.addEventListener('click', onClick);
  return b;
}

/** A file name from a model name: letters, digits, dashes. */
export function exportFileName(name: string): string {
  const base = name.normalize('NFKD').replace(/[^\w-]+/g, '-').replace(/^-+|-+$/g, '') || 'model';
  return `${base}.lipsurf-model.json`;
}

export class ModelsPanel {
  private readonly list = $('models') as HTMLUListElement;
  private readonly empty = $('models-empty');
  private readonly status = $('models-status');
  private readonly error = $('models-error');
  private readonly quarantine = $('quarantine');
  private readonly quarantined = $('quarantined') as HTMLUListElement;
  models: StoredModel[] = [];
  damaged: QuarantinedModel[] = [];
  /** Resolves after the first listing (tests wait on the page's state instead). */
  readonly loaded: Promise<void>;

  constructor(private readonly voice: VoiceClient) {
    onModelsChanged(() => void this.refresh());
    const picker = $('import-file') as HTMLInputElement;
    picker.addEventListener('change', () => {
      const file = picker.files?.[0];
      picker.value = '';
      if (file) void this.importFile(file);
    });
    this.installDrop();
    this.loaded = this.refresh();
    window.__lipsurfModels = { save: (name, json) => saveModel(name, json), list: () => listModels() };
  }

  private say(text: string): void {
    this.error.hidden = true;
    this.status.textContent = text;
  }

  private fail(text: string): void {
    this.status.textContent = '';
    this.error.textContent = text;
    this.error.hidden = false;
  }

  async refresh(): Promise<void> {
    try {
      const { models, quarantined } = await listModels();
      this.models = models;
      this.damaged = quarantined;
      this.render();
    } catch (e) {
      this.fail(`The saved models could not be read: ${(e as Error).message}`);
    }
  }

  private render(): void {
    this.list.replaceChildren(...this.models.map((m) => this.item(m)));
    this.empty.hidden = this.models.length > 0;
    this.quarantine.hidden = this.damaged.length === 0;
    this.quarantined.replaceChildren(
      ...this.damaged.map((q) => {
        const li = document.createElement('li');
        const what = document.createElement('span');
        what.textContent = `${q.name ?? 'A model without a readable name'}: ${q.reason}. `;
        li.append(
          what,
          button('Discard', `Discard the damaged record ${q.name ?? q.id}`, () => void discardQuarantined(q.id)),
        );
        return li;
      }),
    );
    document.getElementById('app')?.setAttribute('data-models', String(this.models.length));
  }

  private item(m: StoredModel): HTMLLIElement {
    const li = document.createElement('li');
    li.dataset['id'] = m.id;
    const name = document.createElement('span');
    name.className = 'name';
    name.textContent = m.name; // text, never HTML: a name may hold markup
    const when = document.createElement('span');
    when.className = 'muted';
    when.textContent = `saved ${new Date(m.savedAt_ms).toLocaleString()}`;
    const rename = button('Rename', `Rename ${m.name}`, () => this.startRename(li, m));
    const exp = button('Export', `Export ${m.name}`, () => this.exportModel(m));
    const del = button('Delete', `Delete ${m.name}`, () => {
      void deleteModel(m.id).then(
        () => this.say(`Deleted “${m.name}”.`),
        (e: Error) => this.fail(`Not deleted: ${e.message}`),
      );
    });
    li.append(name, when, rename, exp, del);
    return li;
  }

  private startRename(li: HTMLLIElement, m: StoredModel): void {
    const input = document.createElement('input');
    input.type = 'text';
    input.value = m.name;
    input.maxLength = 120;
    input.setAttribute('aria-label', `New name for ${m.name}`);
    const ok = button('Save name', `Save the new name of ${m.name}`, () => {
      void renameModel(m.id, input.value).then(
        (r) => this.say(`Renamed to “${r.name}”.`),
        (e: Error) => this.fail(`Not renamed: ${e.message}`),
      );
    });
    const cancel = button('Cancel', 'Cancel renaming', () => this.render());
    li.replaceChildren(input, ok, cancel);
    input.focus();
  }

  private exportModel(m: StoredModel): void {
    const url = URL.createObjectURL(new Blob([m.json], { type: 'application/json' }));
    const a = document.createElement('a');
    a.href = url;
    a.download = exportFileName(m.name);
    document.body.append(a);
    a.click();
    a.remove();
    setTimeout(() => URL.revokeObjectURL(url), 10_000);
    this.say(`Exported “${m.name}” as ${a.download}.`);
  }

  /** Saves a built model; resolves with the stored record. */
  async save(name: string, json: string): Promise<StoredModel> {
    const stored = await saveModel(name, json);
    this.say(`Saved “${stored.name}”.`);
    return stored;
  }

  async importFile(file: File): Promise<void> {
    const app = document.getElementById('app');
    app?.setAttribute('data-import', 'busy');
    try {
      if (file.size > 20 * 1024 * 1024) throw new Error('the file is larger than any model (over 20 MB)');
      const text = await file.text();
      const v = await this.voice.request({ type: 'validate-model', json: text }, 'validated');
      if (!v.ok) throw new Error(v.message);
      const stored = await saveModel(v.name, v.json);
      this.say(`Imported “${stored.name}” from ${file.name}.`);
      app?.setAttribute('data-import', 'done');
    } catch (e) {
      this.fail(`${file.name} was not imported: ${(e as Error).message}. Nothing was changed.`);
      app?.setAttribute('data-import', 'refused');
    }
  }

  private installDrop(): void {
    const zone = $('drop-zone');
    let depth = 0;
    const hasFiles = (e: DragEvent) => e.dataTransfer?.types.includes('Files') ?? false;
    window.addEventListener('dragenter', (e) => {
      if (!hasFiles(e)) return;
      depth++;
      zone.hidden = false;
    });
    window.addEventListener('dragleave', () => {
      depth = Math.max(0, depth - 1);
      if (depth === 0) zone.hidden = true;
    });
    window.addEventListener('dragover', (e) => {
      if (hasFiles(e)) e.preventDefault();
    });
    window.addEventListener('drop', (e) => {
      if (!hasFiles(e)) return;
      e.preventDefault();
      depth = 0;
      zone.hidden = true;
      const file = e.dataTransfer?.files[0];
      if (file) void this.importFile(file);
    });
  }
}
