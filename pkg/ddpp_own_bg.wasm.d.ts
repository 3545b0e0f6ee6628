/* tslint:disable */
/* eslint-disable */
export const memory: WebAssembly.Memory;
export const __wbg_dataset_free: (a: number, b: number) => void;
export const checkLesson: (a: number, b: number) => [number, number, number];
export const datasetMaxBytes: () => number;
export const dataset_charts: (a: number) => [number, number, number];
export const dataset_hasResult: (a: number) => number;
export const dataset_identify: (a: number, b: any, c: number) => [number, number, number];
export const dataset_identifyWith: (a: number, b: any, c: number, d: number) => [number, number, number];
export const dataset_resultJson: (a: number) => [number, number, number, number];
export const dataset_summary: (a: number) => [number, number, number];
export const defaultPoles: (a: number) => [number, number, number];
export const identify: (a: any) => [number, number, number];
export const ownSettings: () => [number, number, number];
export const parseDataset: (a: number, b: number, c: number, d: number, e: number, f: number) => [number, number, number];
export const reportHtml: (a: any) => [number, number, number, number];
export const start: () => void;
export const version: () => [number, number];
export const __wbindgen_malloc: (a: number, b: number) => number;
export const __wbindgen_realloc: (a: number, b: number, c: number, d: number) => number;
export const __wbindgen_free: (a: number, b: number, c: number) => void;
export const __wbindgen_exn_store: (a: number) => void;
export const __externref_table_alloc: () => number;
export const __wbindgen_externrefs: WebAssembly.Table;
export const __externref_table_dealloc: (a: number) => void;
export const __wbindgen_start: () => void;
