// export.js: figures as SVG and PNG, tables as CSV, all made in the browser
// from what is on screen (no server round trip). An SVG export is the same
// SVG element the page shows, with its styles inlined, so it prints sharp.
import { download } from './dom.js';

const XMLNS = 'http://www.w3.org/2000/svg';

/** Serialise an <svg> to standalone SVG text (fonts, colours inlined). */
export function svgText(svg) {
  const clone = svg.cloneNode(true);
  clone.setAttribute('xmlns', XMLNS);
  clone.setAttribute('xmlns:xlink', 'http://www.w3.org/1999/xlink');
  const w = svg.getAttribute('width') || svg.viewBox.baseVal.width;
  const hgt = svg.getAttribute('height') || svg.viewBox.baseVal.height;
  clone.setAttribute('width', w);
  clone.setAttribute('height', hgt);
  // a white background so the PNG and print are not transparent
  const bg = document.createElementNS(XMLNS, 'rect');
  bg.setAttribute('width', '100%');
  bg.setAttribute('height', '100%');
  bg.setAttribute('fill', 'white');
  clone.insertBefore(bg, clone.firstChild);
  if (!clone.getAttribute('font-family')) clone.setAttribute('font-family', 'system-ui, sans-serif');
  return '<?xml version="1.0" encoding="UTF-8"?>\n' + new XMLSerializer().serializeToString(clone);
}

export function saveSvg(svg, name) {
  download(new Blob([svgText(svg)], { type: 'image/svg+xml' }), name + '.svg');
}

/** Render the SVG to a PNG at `scale` times its size (300 dpi-ish at 3). */
export function pngBlob(svg, scale = 3) {
  const text = svgText(svg);
  const w = +svg.getAttribute('width') || svg.getBoundingClientRect().width;
  const hgt = +svg.getAttribute('height') || svg.getBoundingClientRect().height;
  return new Promise((resolve, reject) => {
    const img = new Image();
    img.onload = () => {
      const c = document.createElement('canvas');
      c.width = Math.round(w * scale);
      c.height = Math.round(hgt * scale);
      const ctx = c.getContext('2d');
      ctx.fillStyle = '#fff';
      ctx.fillRect(0, 0, c.width, c.height);
      ctx.drawImage(img, 0, 0, c.width, c.height);
      c.toBlob((b) => (b ? resolve(b) : reject(new Error('PNG encoding failed'))), 'image/png');
    };
    img.onerror = () => reject(new Error('the SVG could not be rasterised'));
    img.src = 'data:image/svg+xml;charset=utf-8,' + encodeURIComponent(text);
  });
}

export async function savePng(svg, name, scale = 3) {
  download(await pngBlob(svg, scale), name + '.png');
}

function csvCell(v) {
  if (v === null || v === undefined) return '';
  if (typeof v === 'number') return Number.isFinite(v) ? String(v) : '';
  const s = String(v);
  return /[",\n\r]/.test(s) ? '"' + s.replace(/"/g, '""') + '"' : s;
}

/** CSV text of rows (objects) in the order of columns [{key, label}]. */
export function csvText(columns, rows) {
  const head = columns.map((c) => csvCell(c.label || c.key)).join(',');
  const body = rows.map((r) => columns.map((c) => csvCell(c.csv ? c.csv(r) : r[c.key])).join(','));
  return [head, ...body].join('\r\n') + '\r\n';
}

export function saveCsv(columns, rows, name) {
  download(new Blob([csvText(columns, rows)], { type: 'text/csv' }), name + '.csv');
}

/** A safe file name from a title. */
export const slug = (s) => String(s).toLowerCase().replace(/[^a-z0-9]+/g, '-').replace(/^-|-$/g, '') || 'figure';
