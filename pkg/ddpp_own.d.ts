/* tslint:disable */
/* eslint-disable */

/**
 * A recorded data set and its last identification.
 */
export class Dataset {
    private constructor();
    free(): void;
    [Symbol.dispose](): void;
    /**
     * The charts of the last result as chart specifications, for the lab module's `drawChart`
     * and `chartSvg`: `{poleMap, residuals: [one per state], predictions: [one per state, or
     * none without validation], closedLoops, clouds: [{label, points, marker, color}]}` (see
     * [`crate::figures::from_identify::charts`]), a few thousand numbers each however long the
     * record.
     */
    charts(): any;
    /**
     * Whether the last result is there (a worker asked to export checks it before re-running).
     */
    hasResult(): boolean;
    /**
     * [`Dataset::identify`] with a second record to validate on (`validation.kind = "file"`;
     * the same columns).
     */
    identifyWith(request: any, validation: Dataset, progress?: Function | null): any;
    /**
     * Runs every estimator for `request` (a [`crate::identify::DatasetRequest`]; unknown fields
     * are refused), validates and bootstraps as it asks, and keeps the result for the charts and
     * the export. `progress(stage, fraction)` is called as the work proceeds (stages
     * `identify`, `validate`, `bootstrap`, `done`; an exception in it is ignored). Returns the
     * result without its long series (see [`Dataset::charts`]). On an error the previous result
     * is kept.
     */
    identify(request: any, progress?: Function | null): any;
    /**
     * The last result in the CLI's `identify --json` shape, every series included.
     */
    resultJson(): string;
    /**
     * `{name, format, rows, columns: [{name, missing}], delimiter, decimalComma,
     * commentSamplingPeriod, warnings, suggestion}`; `suggestion` is a request (see
     * [`crate::identify::DatasetRequest`]) to fill the form from.
     */
    summary(): any;
}

/**
 * Checks a lesson file's text against the format and every step's setting against the link's
 * allow-list (see [`crate::lesson`]); returns the lesson, or throws an `Error` naming the step
 * and the field. In this module, which the page loads only when a lesson opens, not in the lab
 * module, whose size every page load pays.
 */
export function checkLesson(text: string): any;

/**
 * The longest file text [`parse_dataset`] accepts, in bytes ([`crate::dataset::MAX_BYTES`]): the
 * worker refuses a longer text before copying it into the module's memory.
 */
export function datasetMaxBytes(): number;

/**
 * `n` default desired poles as `[[re, im], …]` (distinct, real, inside the unit circle).
 */
export function defaultPoles(n: number): any;

/**
 * Runs the data-driven pole-placement method on a record in the CLI's JSON `identify` input
 * shape (`{x0, u0, poles, …}`); returns the CLI's output shape.
 */
export function identify(input: any): any;

/**
 * The own-data settings beyond the columns, window, poles and method, with their defaults and
 * ranges, for the page's form (see [`crate::identify::OwnSettings`]).
 */
export function ownSettings(): any;

/**
 * Parses a CSV text (or the CLI's JSON) named `name` into a [`Dataset`]; `delimiter` is
 * `comma`, `semicolon` or `tab` to override the detection (empty: detect). Errors name the
 * line and column.
 */
export function parseDataset(text: string, name: string, delimiter?: string | null): Dataset;

/**
 * The handout of a setting as one self-contained HTML file, the same as `ddpp report` writes
 * ([`crate::figures::report::build`]): `request` is `{config, preset?, link?, montecarlo?:
 * {config, summary}, validation?: {tiltDeg, horizon, boundDeg}}`, read against an allow-list
 * ([`crate::figures::report::ReportRequest::from_value`]); errors name the field. Lives in this
 * module, not the lab's, which has no room for the report builder and the SVG drawing.
 */
export function reportHtml(request: any): string;

/**
 * Installs the panic hook (a panic would otherwise show as "unreachable" with no message).
 */
export function start(): void;

/**
 * The crate version.
 */
export function version(): string;

export type InitInput = RequestInfo | URL | Response | BufferSource | WebAssembly.Module;

export interface InitOutput {
    readonly memory: WebAssembly.Memory;
    readonly __wbg_dataset_free: (a: number, b: number) => void;
    readonly checkLesson: (a: number, b: number) => [number, number, number];
    readonly datasetMaxBytes: () => number;
    readonly dataset_charts: (a: number) => [number, number, number];
    readonly dataset_hasResult: (a: number) => number;
    readonly dataset_identify: (a: number, b: any, c: number) => [number, number, number];
    readonly dataset_identifyWith: (a: number, b: any, c: number, d: number) => [number, number, number];
    readonly dataset_resultJson: (a: number) => [number, number, number, number];
    readonly dataset_summary: (a: number) => [number, number, number];
    readonly defaultPoles: (a: number) => [number, number, number];
    readonly identify: (a: any) => [number, number, number];
    readonly ownSettings: () => [number, number, number];
    readonly parseDataset: (a: number, b: number, c: number, d: number, e: number, f: number) => [number, number, number];
    readonly reportHtml: (a: any) => [number, number, number, number];
    readonly start: () => void;
    readonly version: () => [number, number];
    readonly __wbindgen_malloc: (a: number, b: number) => number;
    readonly __wbindgen_realloc: (a: number, b: number, c: number, d: number) => number;
    readonly __wbindgen_free: (a: number, b: number, c: number) => void;
    readonly __wbindgen_exn_store: (a: number) => void;
    readonly __externref_table_alloc: () => number;
    readonly __wbindgen_externrefs: WebAssembly.Table;
    readonly __externref_table_dealloc: (a: number) => void;
    readonly __wbindgen_start: () => void;
}

export type SyncInitInput = BufferSource | WebAssembly.Module;

/**
 * Instantiates the given `module`, which can either be bytes or
 * a precompiled `WebAssembly.Module`.
 *
 * @param {{ module: SyncInitInput }} module - Passing `SyncInitInput` directly is deprecated.
 *
 * @returns {InitOutput}
 */
export function initSync(module: { module: SyncInitInput } | SyncInitInput): InitOutput;

/**
 * If `module_or_path` is {RequestInfo} or {URL}, makes a request and
 * for everything else, calls `WebAssembly.instantiate` directly.
 *
 * @param {{ module_or_path: InitInput | Promise<InitInput> }} module_or_path - Passing `InitInput` directly is deprecated.
 *
 * @returns {Promise<InitOutput>}
 */
export default function __wbg_init (module_or_path?: { module_or_path: InitInput | Promise<InitInput> } | InitInput | Promise<InitInput>): Promise<InitOutput>;
