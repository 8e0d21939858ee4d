// palette.js: group colours, dashes and symbols. Okabe & Ito's colour-blind
// safe set; every group also gets its own dash pattern and dot symbol so a
// figure still reads in greyscale print.
export const OKABE_ITO = ['#0072B2', '#D55E00', '#009E73', '#CC79A7', '#E69F00', '#56B4E9', '#000000', '#F0E442'];
// as the paper: RFS blue, FFS red(dish)
const FIXED = { RFS: '#0072B2', FFS: '#D55E00', MFS: '#009E73', combined: '#000000' };
const DASHES = ['', '6,3', '2,2', '8,3,2,3', '1,3', '10,4'];
const SYMBOLS = ['circle', 'square', 'triangle', 'diamond', 'cross', 'star', 'wye', 'times'];
const FIXED_STYLE = { RFS: 0, FFS: 1, MFS: 2 };

/** {color, dash, symbol} for each group key, stable across a page. */
export function groupStyles(keys) {
  const out = {};
  let i = 0;
  for (const k of keys) {
    const idx = k in FIXED_STYLE ? FIXED_STYLE[k] : 3 + (i++ % 5);
    out[k] = {
      color: FIXED[k] || OKABE_ITO[idx % OKABE_ITO.length],
      dash: DASHES[idx % DASHES.length],
      symbol: SYMBOLS[idx % SYMBOLS.length],
    };
  }
  return out;
}
export const VARIANT_COLORS = { full: '#000000', hat: '#0072B2', '4seg': '#D55E00', '3seg': '#009E73', '2seg': '#CC79A7' };
export const VARIANT_DASH = { full: '', hat: '6,3', '4seg': '2,2', '3seg': '8,3,2,3', '2seg': '1,3' };
