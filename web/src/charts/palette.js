// palette.js: group colours, dashes and symbols. Okabe & Ito's colour-blind
// safe set; every group also gets its own dash pattern and dot symbol so a
// figure still reads in greyscale print.
import { patternNames } from '../model.js';
export const OKABE_ITO = ['#0072B2', '#D55E00', '#009E73', '#CC79A7', '#E69F00', '#56B4E9', '#000000', '#F0E442'];
// as the paper: the first pattern (RFS) blue, the last (FFS) red(dish), the
// middle ones green (the patterns are the server's, GET /model patterns)
const FIXED = { combined: '#000000' };
const DASHES = ['', '6,3', '2,2', '8,3,2,3', '1,3', '10,4'];
const SYMBOLS = ['circle', 'square', 'triangle', 'diamond', 'cross', 'star', 'wye', 'times'];
const patternStyle = (k) => {
  const p = patternNames(), i = p.indexOf(k);
  return i < 0 ? -1 : i === 0 ? 0 : i === p.length - 1 ? 1 : 2;
};

/** {color, dash, symbol} for each group key, stable across a page. */
export function groupStyles(keys) {
  const out = {};
  let i = 0;
  for (const k of keys) {
    const ps = patternStyle(k);
    const idx = ps >= 0 ? ps : 3 + (i++ % 5);
    out[k] = {
      color: FIXED[k] || OKABE_ITO[idx % OKABE_ITO.length],
      dash: DASHES[idx % DASHES.length],
      symbol: SYMBOLS[idx % SYMBOLS.length],
    };
  }
  return out;
}
// the model variants by their place in the server's list (GET /model
// variants): the first (the full model, the reference) black and solid,
// then the Okabe & Ito colours and the dashes in turn, so a variant the
// server adds gets a style of its own
const VARIANT_COLORS = ['#000000', ...OKABE_ITO.filter((c) => c !== '#000000')];
/** {variant: {color, dash}} for the variants in the server's order. */
export function variantStyles(variants) {
  return Object.fromEntries(variants.map((v, i) => [v, { color: VARIANT_COLORS[i % VARIANT_COLORS.length], dash: DASHES[i % DASHES.length] }]));
}
