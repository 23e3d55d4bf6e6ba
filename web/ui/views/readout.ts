// The readout's picture: its text in monospace cells on a canvas, of which each frame redraws
// only the cells whose character changed, from glyphs rasterised once.
//
// Why not the text itself: a change of any text in the page has the browser lay out and
// repaint the document, which allocates some 12-16 KB of its garbage-collected heap; at 60
// updates a second that is a full collection (3-8 ms of the main thread) every 6 s of
// playback. The readout's text stays in the DOM, as the fallback content of the canvas (read
// by assistive technology and tests, and never laid out), and the canvas shows it.

/** Where each character of a text goes: its cell, row by row. */
export interface ReadoutLayout {
  /** The text laid out. */
  text: string;
  /** Cells across, and rows, the layout needs. */
  columns: number;
  rows: number;
  /** Per character: its column and row. */
  column: Uint16Array;
  row: Uint16Array;
}

/** The characters of the readout's text (flow.ts): rasterised ahead of playback. */
const READOUT_GLYPHS = '0123456789.-–·sjawflrecdgton';

/** The readout's padding, CSS px (drawn inside the canvas: CSS padding would scale its bitmap). */
const READOUT_PAD_X_PX = 8;
const READOUT_PAD_Y_PX = 6;

/** Between fields: a line may break after it (the separator stays at the end of the line). */
export const READOUT_SEPARATOR = ' · ';

/**
 * Lays `text` into lines of at most `columns` cells, breaking only after a field separator
 * (a field longer than a line breaks where the line ends). Pure.
 */
export function readoutLayout(text: string, columns: number): ReadoutLayout {
  const width = Math.max(1, Math.floor(columns));
  const fields: string[] = [];
  let from = 0;
  for (;;) {
    const at = text.indexOf(READOUT_SEPARATOR, from);
    if (at < 0) {
      fields.push(text.slice(from));
      break;
    }
    fields.push(text.slice(from, at + READOUT_SEPARATOR.length));
    from = at + READOUT_SEPARATOR.length;
  }
  const column = new Uint16Array(text.length);
  const row = new Uint16Array(text.length);
  let r = 0;
  let c = 0;
  let i = 0;
  let widest = 0;
  for (const field of fields) {
    // The separator's trailing space may hang past the line's end.
    const needs = field.endsWith(' ') ? field.length - 1 : field.length;
    if (c > 0 && c + needs > width) {
      r++;
      c = 0;
    }
    for (let k = 0; k < field.length; k++, i++) {
      if (c >= width && !(k === field.length - 1 && field[k] === ' ')) {
        r++;
        c = 0;
      }
      column[i] = c;
      row[i] = r;
      c++;
      widest = Math.max(widest, Math.min(c, width));
    }
  }
  return { text, columns: Math.max(1, widest), rows: text.length ? r + 1 : 1, column, row };
}

/**
 * The characters of `next` whose cell shows something else than in `previous` (a different
 * character, or a cell `previous` did not fill), and the cells of `previous` that `next`
 * leaves empty. Pure; the painter redraws exactly these.
 */
export function changedCells(previous: ReadoutLayout | null, next: ReadoutLayout): { draw: number[]; clear: { column: number; row: number }[] } {
  const shown = new Map<number, string>();
  const key = (column: number, row: number) => row * 65536 + column;
  if (previous) for (let i = 0; i < previous.text.length; i++) shown.set(key(previous.column[i]!, previous.row[i]!), previous.text[i]!);
  const draw: number[] = [];
  for (let i = 0; i < next.text.length; i++) {
    const k = key(next.column[i]!, next.row[i]!);
    if (shown.get(k) !== next.text[i]) draw.push(i);
    shown.delete(k);
  }
  const clear = [...shown.keys()].map((k) => ({ column: k % 65536, row: Math.floor(k / 65536) }));
  return { draw, clear };
}

/** A sprite: where a text's pixels are in an atlas page, `width` in CSS pixels. */
export interface Sprite {
  page: OffscreenCanvas;
  /** Device pixels in the page. */
  sx: number;
  sy: number;
  sw: number;
  sh: number;
  width: number;
}

/** Atlas pages' width, device px: short texts (glyphs, values) are packed in rows of it. */
const ATLAS_WIDTH_PX = 512;
/** Rows of sprites per atlas page. */
const ATLAS_ROWS = 16;

/**
 * Texts of one font and colour, each rasterised once into a shared atlas at the device scale
 * and drawn from there: a new canvas per text, or fillText of it in every frame, would each
 * allocate in the page's garbage-collected heap again and again.
 */
export class GlyphSprites {
  private static probe: OffscreenCanvasRenderingContext2D | null = null;
  private readonly cache = new Map<string, Sprite>();
  private readonly pages: OffscreenCanvasRenderingContext2D[] = [];
  /** The next free slot: its page, row and device x. */
  private next = { page: -1, row: ATLAS_ROWS, x: 0 };

  constructor(
    readonly font: string,
    readonly color: string,
    /** Device pixels per CSS pixel. */
    readonly scale: number,
    /** The cell's CSS height (the line's height). */
    readonly cellHeight: number,
    /** Where in the cell the text sits: on its middle, or its bottom on the cell's bottom. */
    readonly baseline: 'middle' | 'bottom' = 'middle',
  ) {}

  /** The sprite of `text`, rasterised on first use. */
  sprite(text: string): Sprite {
    const hit = this.cache.get(text);
    if (hit) return hit;
    const probe = (GlyphSprites.probe ??= new OffscreenCanvas(1, 1).getContext('2d')!);
    probe.font = this.font;
    const width = Math.max(1, Math.ceil(probe.measureText(text).width));
    const sw = Math.min(ATLAS_WIDTH_PX, Math.ceil(width * this.scale) + 1);
    const sh = Math.ceil(this.cellHeight * this.scale);
    if (this.next.x + sw > ATLAS_WIDTH_PX) this.next = { page: this.next.page, row: this.next.row + 1, x: 0 };
    if (this.next.row >= ATLAS_ROWS) {
      const page = new OffscreenCanvas(ATLAS_WIDTH_PX, ATLAS_ROWS * sh).getContext('2d')!;
      page.font = this.font;
      page.fillStyle = this.color;
      page.textBaseline = this.baseline;
      this.pages.push(page);
      this.next = { page: this.pages.length - 1, row: 0, x: 0 };
    }
    const ctx = this.pages[this.next.page]!;
    const sx = this.next.x;
    const sy = this.next.row * sh;
    ctx.setTransform(this.scale, 0, 0, this.scale, sx, sy);
    ctx.fillText(text, 0, this.baseline === 'middle' ? this.cellHeight / 2 : this.cellHeight);
    this.next.x += sw;
    const made = { page: ctx.canvas, sx, sy, sw, sh, width };
    this.cache.set(text, made);
    return made;
  }

  /** The advance of `text` in this font, CSS px (unrounded: the pitch of a monospace line). */
  advance(text: string): number {
    const probe = (GlyphSprites.probe ??= new OffscreenCanvas(1, 1).getContext('2d')!);
    probe.font = this.font;
    return probe.measureText(text).width || 1;
  }

  /** Rasterises `texts` now (before playback), so no frame of it makes a sprite. */
  prepare(texts: Iterable<string>): void {
    for (const t of texts) this.sprite(t);
  }

  /** Draws `s` with its top left at (x, y) CSS px of a context scaled by `scale`. */
  draw(ctx: CanvasRenderingContext2D | OffscreenCanvasRenderingContext2D, s: Sprite, x: number, y: number): void {
    ctx.drawImage(s.page, s.sx, s.sy, s.sw, s.sh, x, y, s.sw / this.scale, s.sh / this.scale);
  }

  get size(): number {
    return this.cache.size;
  }
}

/** The readout's canvas: shows a text in cells, redrawing only changed ones. */
export class ReadoutCanvas {
  private ctx: CanvasRenderingContext2D | null = null;
  private glyphs: GlyphSprites | null = null;
  private shown: ReadoutLayout | null = null;
  private text = '';
  /** CSS pixels: padding, a cell's size, the canvas' width. */
  private metrics = { padX: 0, padY: 0, cellWidth: 8, lineHeight: 16, width: 0 };

  constructor(readonly canvas: HTMLCanvasElement) {
    new ResizeObserver(() => this.resize()).observe(canvas);
  }

  /** Shows `text` (the same text again draws nothing). */
  show(text: string): void {
    if (text === this.text && this.shown) return;
    this.text = text;
    if (!this.ctx) return; // drawn on the first resize
    const layout = readoutLayout(text, this.columns());
    if (this.shown && layout.rows !== this.shown.rows) {
      this.setRows(layout.rows);
      return;
    }
    this.paint(this.shown, layout);
  }

  private columns(): number {
    const m = this.metrics;
    return Math.max(1, Math.floor((m.width - 2 * m.padX) / m.cellWidth));
  }

  /** The canvas' rows changed: its CSS height follows (a layout, rare), and the resize redraws. */
  private setRows(rows: number): void {
    const m = this.metrics;
    this.canvas.style.height = `${rows * m.lineHeight + 2 * m.padY}px`;
    this.shown = null;
  }

  /** Size, font and colour from the canvas' CSS (a ResizeObserver callback: layout is current). */
  private resize(): void {
    const style = getComputedStyle(this.canvas);
    const scale = window.devicePixelRatio || 1;
    const width = this.canvas.clientWidth;
    const height = this.canvas.clientHeight;
    const font = `${style.fontWeight} ${style.fontSize} ${style.fontFamily}`;
    const fontPx = parseFloat(style.fontSize) || 13;
    const lineHeight = Math.round(fontPx * 1.35);
    const padX = READOUT_PAD_X_PX;
    const padY = READOUT_PAD_Y_PX;
    this.canvas.width = Math.max(1, Math.round(width * scale));
    this.canvas.height = Math.max(1, Math.round(height * scale));
    const ctx = this.canvas.getContext('2d');
    if (!ctx) return;
    this.ctx = ctx;
    ctx.setTransform(scale, 0, 0, scale, 0, 0);
    if (!this.glyphs || this.glyphs.font !== font || this.glyphs.color !== style.color || this.glyphs.scale !== scale || this.glyphs.cellHeight !== lineHeight) {
      this.glyphs = new GlyphSprites(font, style.color, scale, lineHeight);
    }
    // Every character a readout has (its words, digits, signs) is rasterised before playback.
    this.glyphs.prepare(READOUT_GLYPHS);
    this.metrics = { padX, padY, cellWidth: this.glyphs.advance('0'), lineHeight, width };
    const layout = readoutLayout(this.text, this.columns());
    const wanted = layout.rows * lineHeight + 2 * padY;
    if (Math.abs(wanted - height) > 0.5 && this.text) {
      this.setRows(layout.rows);
      return;
    }
    this.shown = null;
    this.paint(null, layout);
  }

  private paint(previous: ReadoutLayout | null, next: ReadoutLayout): void {
    const ctx = this.ctx;
    const glyphs = this.glyphs;
    if (!ctx || !glyphs) return;
    const m = this.metrics;
    // Whole pixels: a glyph drawn at a fraction of one would be resampled, and blur.
    const cellAt = (column: number, row: number) => ({ x: Math.round(m.padX + column * m.cellWidth), y: m.padY + row * m.lineHeight });
    if (!previous) ctx.clearRect(0, 0, this.canvas.width, this.canvas.height);
    const { draw, clear } = changedCells(previous, next);
    for (const cell of clear) {
      const { x, y } = cellAt(cell.column, cell.row);
      ctx.clearRect(x, y, Math.ceil(m.cellWidth), m.lineHeight);
    }
    for (const i of draw) {
      const { x, y } = cellAt(next.column[i]!, next.row[i]!);
      // A changed cell is cleared first: the glyphs are drawn over transparent pixels.
      if (previous) ctx.clearRect(x, y, Math.ceil(m.cellWidth), m.lineHeight);
      const ch = next.text[i]!;
      if (ch === ' ') continue;
      glyphs.draw(ctx, glyphs.sprite(ch), x, y);
    }
    this.shown = next;
  }
}
