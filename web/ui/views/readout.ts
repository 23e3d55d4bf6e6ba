// The readout's picture: its text in monospace cells on a canvas, of which each frame redraws
// only the cells whose character changed, from glyphs rasterised once.
//
// Why not the text itself: a change of any text in the page has the browser lay out and
// repaint the document, which allocates some 12-16 KB of its garbage-collected heap; at 60
// updates a second that is a full collection (3-8 ms of the main thread) every 6 s of
// playback. The readout's text stays in the DOM, as the fallback content of the canvas (read
// by assistive technology and tests, and never laid out), and the canvas shows it.

import { onPixelRatioChange } from './pixel-ratio.ts';

/** Between fields: a line may break after one (its dot stays at the end of the line). */
export const READOUT_SEPARATOR = ' · ';

/** The characters of the readout's text (flow.ts): rasterised ahead of playback. */
const READOUT_GLYPHS = '0123456789.-–·sjawflrecdgton';

/** The readout's padding, CSS px (drawn inside the canvas: CSS padding would scale its bitmap). */
const PAD_X_PX = 8;
const PAD_Y_PX = 6;

/**
 * `text` in lines of at most `columns` cells, broken only after a field separator (a field
 * longer than a line breaks where the line ends). Pure.
 */
export function readoutRows(text: string, columns: number): string[] {
  const width = Math.max(1, Math.floor(columns));
  const fields = text.split(READOUT_SEPARATOR);
  const rows: string[] = [];
  let line = '';
  fields.forEach((field, i) => {
    const tail = i < fields.length - 1 ? 2 : 0; // the ' ·' a break after this field leaves
    if (line && line.length + READOUT_SEPARATOR.length + field.length + tail > width) {
      rows.push(line + ' ·');
      line = field;
    } else {
      line = line ? line + READOUT_SEPARATOR + field : field;
    }
    while (line.length > width) {
      rows.push(line.slice(0, width));
      line = line.slice(width);
    }
  });
  rows.push(line);
  return rows;
}

/** The cells (row, column) that show another character in `next` than in `previous`. Pure. */
export function changedCells(previous: readonly string[], next: readonly string[]): [number, number][] {
  const cells: [number, number][] = [];
  for (let r = 0; r < Math.max(previous.length, next.length); r++) {
    const a = previous[r] ?? '';
    const b = next[r] ?? '';
    for (let c = 0; c < Math.max(a.length, b.length); c++) if ((a[c] ?? ' ') !== (b[c] ?? ' ')) cells.push([r, c]);
  }
  return cells;
}

/** A sprite: where a text's pixels are in an atlas page (device px), `width` in CSS px. */
export interface Sprite {
  page: OffscreenCanvas;
  sx: number;
  sy: number;
  sw: number;
  sh: number;
  width: number;
}

/** Atlas pages: rows of this many device pixels, this many rows a page. */
const ATLAS_WIDTH_PX = 512;
const ATLAS_ROWS = 16;

let probe: OffscreenCanvasRenderingContext2D | null = null;

/** Width of `text` in `font`, CSS px. */
function measure(font: string, text: string): number {
  probe ??= new OffscreenCanvas(1, 1).getContext('2d')!;
  probe.font = font;
  return probe.measureText(text).width;
}

/**
 * Texts of one font and colour, each rasterised once into an atlas at the device scale and
 * drawn from there: a canvas per text, or fillText in every frame, would each allocate in the
 * page's garbage-collected heap again and again.
 */
export class GlyphSprites {
  private readonly cache = new Map<string, Sprite>();
  private page: OffscreenCanvasRenderingContext2D | null = null;
  private row = ATLAS_ROWS;
  private x = 0;

  constructor(
    readonly font: string,
    readonly color: string,
    /** Device pixels per CSS pixel. */
    readonly scale: number,
    /** A cell's CSS height. */
    readonly cellHeight: number,
    /** Where the text sits in its cell: on the middle, or its bottom on the cell's bottom. */
    readonly baseline: 'middle' | 'bottom' = 'middle',
  ) {}

  /** The sprite of `text`, rasterised on first use. */
  sprite(text: string): Sprite {
    let s = this.cache.get(text);
    if (s) return s;
    const width = Math.ceil(measure(this.font, text));
    const sw = Math.min(ATLAS_WIDTH_PX, Math.ceil(width * this.scale) + 1);
    const sh = Math.ceil(this.cellHeight * this.scale);
    if (this.x + sw > ATLAS_WIDTH_PX) this.row++, (this.x = 0);
    if (!this.page || this.row >= ATLAS_ROWS) {
      this.page = new OffscreenCanvas(ATLAS_WIDTH_PX, ATLAS_ROWS * sh).getContext('2d')!;
      this.page.font = this.font;
      this.page.fillStyle = this.color;
      this.page.textBaseline = this.baseline;
      this.row = 0;
      this.x = 0;
    }
    s = { page: this.page.canvas, sx: this.x, sy: this.row * sh, sw, sh, width };
    this.page.setTransform(this.scale, 0, 0, this.scale, s.sx, s.sy);
    this.page.fillText(text, 0, this.baseline === 'middle' ? this.cellHeight / 2 : this.cellHeight);
    this.x += sw;
    this.cache.set(text, s);
    return s;
  }

  /** Rasterises `texts` now (before playback), so no frame of it makes a sprite. */
  prepare(texts: Iterable<string>): void {
    for (const t of texts) this.sprite(t);
  }

  /** Draws the sprite of `text` with its top left at (x, y), CSS px of a context scaled by `scale`. */
  draw(ctx: CanvasRenderingContext2D | OffscreenCanvasRenderingContext2D, text: string, x: number, y: number): void {
    const s = this.sprite(text);
    ctx.drawImage(s.page, s.sx, s.sy, s.sw, s.sh, x, y, s.sw / this.scale, s.sh / this.scale);
  }
}

/** The readout's canvas: shows a text in cells, redrawing only changed ones. */
export class ReadoutCanvas {
  private ctx: CanvasRenderingContext2D | null = null;
  private glyphs: GlyphSprites | null = null;
  /** The rows on the canvas now (null: nothing drawn yet). */
  private shown: string[] | null = null;
  private text = '';
  /** CSS px: a cell's width (a monospace advance, unrounded) and height, and the cells across. */
  private cell = { width: 8, height: 16, columns: 1 };

  /** The text in the DOM: one node, rewritten in place (setting `value` makes a node each time). */
  private readonly fallbackText = document.createTextNode('');

  /** `fallback`: the element inside the canvas that holds the text for assistive technology. */
  constructor(readonly canvas: HTMLCanvasElement, fallback: HTMLElement) {
    fallback.replaceChildren(this.fallbackText);
    new ResizeObserver(() => this.resize()).observe(canvas);
    onPixelRatioChange(() => this.resize());
  }

  /** Shows `text`, on the canvas and in the fallback (the same text again draws nothing). */
  show(text: string): void {
    this.text = text;
    this.fallbackText.data = text;
    if (!this.ctx) return; // drawn on the first resize
    const rows = readoutRows(text, this.cell.columns);
    // Another number of rows: the canvas takes their height, and they are drawn at once.
    if (this.shown && rows.length !== this.shown.length) this.fit(rows);
    else this.paint(rows);
  }

  /**
   * Gives the canvas the height of `rows` (its resize then redraws it at the new size) and
   * draws them now: when the height does not change after all (a CSS limit), no resize comes.
   */
  private fit(rows: string[]): void {
    // The canvas' borders are inside its CSS height (border-box); its client height is not.
    const borders_px = this.canvas.offsetHeight - this.canvas.clientHeight;
    this.canvas.style.height = `${rows.length * this.cell.height + 2 * PAD_Y_PX + borders_px}px`;
    this.shown = null;
    this.paint(rows);
  }

  /** Size, font and colour from the canvas' CSS (a ResizeObserver callback: layout is current). */
  private resize(): void {
    const style = getComputedStyle(this.canvas);
    const scale = window.devicePixelRatio || 1;
    const { clientWidth, clientHeight } = this.canvas;
    const font = `${style.fontWeight} ${style.fontSize} ${style.fontFamily}`;
    const height = Math.round((parseFloat(style.fontSize) || 13) * 1.35);
    this.canvas.width = Math.max(1, Math.round(clientWidth * scale));
    this.canvas.height = Math.max(1, Math.round(clientHeight * scale));
    this.ctx = this.canvas.getContext('2d');
    this.ctx?.setTransform(scale, 0, 0, scale, 0, 0);
    const g = this.glyphs;
    if (!g || g.font !== font || g.color !== style.color || g.scale !== scale || g.cellHeight !== height) {
      this.glyphs = new GlyphSprites(font, style.color, scale, height);
      // Every character a readout has is rasterised now, before playback.
      this.glyphs.prepare(READOUT_GLYPHS);
    }
    const width = measure(font, '0') || 8;
    this.cell = { width, height, columns: Math.max(1, Math.floor((clientWidth - 2 * PAD_X_PX) / width)) };
    this.shown = null;
    const rows = readoutRows(this.text, this.cell.columns);
    if (this.text && Math.abs(rows.length * height + 2 * PAD_Y_PX - clientHeight) > 0.5) this.fit(rows);
    else this.paint(rows);
  }

  private paint(rows: string[]): void {
    const { ctx, glyphs, cell } = this;
    if (!ctx || !glyphs) return;
    if (!this.shown) ctx.clearRect(0, 0, this.canvas.width, this.canvas.height);
    for (const [r, c] of changedCells(this.shown ?? [], rows)) {
      // Whole pixels: a glyph drawn at a fraction of one would be resampled, and blur.
      const x = Math.round(PAD_X_PX + c * cell.width);
      const y = PAD_Y_PX + r * cell.height;
      ctx.clearRect(x, y, Math.ceil(cell.width), cell.height);
      const ch = rows[r]?.[c] ?? ' ';
      if (ch !== ' ') glyphs.draw(ctx, ch, x, y);
    }
    this.shown = rows;
  }
}
