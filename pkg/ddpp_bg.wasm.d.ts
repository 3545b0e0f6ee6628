/* tslint:disable */
/* eslint-disable */
export const memory: WebAssembly.Memory;
export const __wbg_lab_free: (a: number, b: number) => void;
export const decodeHash: (a: number, b: number) => [number, number, number];
export const defaults: () => [number, number, number];
export const encodeHash: (a: any, b: number, c: number) => [number, number, number, number];
export const freshSeed: () => [number, number, number];
export const identify: (a: any) => [number, number, number];
export const lab_new: () => number;
export const lab_run: (a: number, b: any) => [number, number, number];
export const lab_runFast: (a: number, b: any) => [number, number, number];
export const lab_simulations: (a: number) => number;
export const paperTable: () => [number, number, number];
export const parsePoles: (a: number, b: number, c: number, d: number, e: number) => [number, number, number];
export const presets: () => [number, number, number];
export const start: () => void;
export const trapForTesting: () => void;
export const validateConfig: (a: any) => [number, number];
export const version: () => [number, number];
export const __wbindgen_malloc: (a: number, b: number) => number;
export const __wbindgen_realloc: (a: number, b: number, c: number, d: number) => number;
export const __wbindgen_free: (a: number, b: number, c: number) => void;
export const __wbindgen_exn_store: (a: number) => void;
export const __externref_table_alloc: () => number;
export const __wbindgen_externrefs: WebAssembly.Table;
export const __externref_table_dealloc: (a: number) => void;
export const __wbindgen_start: () => void;
