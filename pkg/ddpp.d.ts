/* tslint:disable */
/* eslint-disable */

/**
 * The page's lab, `Lab` in JavaScript: the core's caching pipeline ([`crate::experiment::Lab`])
 * with the last result on screen, for the figures, the exports and the validation on the plant.
 * Its exports come in three blocks, one per job (see the module's doc).
 */
export class Lab {
    free(): void;
    [Symbol.dispose](): void;
    /**
     * Takes a validation computed elsewhere (by a worker's lab, from [`PageLab::validate_gain`]):
     * `transfer` is `{config, settings, runs: [{label, kind, gains, samples}], skipped}`,
     * `states` every run's trajectory one after the other, and `settings` the settings on
     * screen. It must be of this lab's last result and of `settings`: the same configuration,
     * the same settings, and runs that [`crate::studies::ValidationPlan::adopt`] finds to be
     * this result's gains with their trajectories; otherwise it is refused (an `Error` saying
     * what does not match) and the lab keeps what it had. Returns the verdicts as
     * [`PageLab::validate`] does; the trajectories stay here for the drawings.
     */
    adoptValidation(transfer: any, states: Float64Array | number[], settings: any): any;
    /**
     * The last record as CSV (see [`crate::experiment::RunResult::to_csv`]; the page's "data
     * (CSV)" export).
     */
    csv(): string;
    /**
     * Draws a time-series panel of the last result: `kind` is `noise` (state index), `excitation`
     * (input index) or `state` (state index). Returns the layout, for hover readouts.
     */
    drawPanel(canvas: HTMLCanvasElement, kind: string, index: number, dpr: number): any;
    /**
     * Draws the pole map of subsystem `sub` (0 or 1) of the last result on `canvas` (its
     * backing store sized by the page for `dpr`); `zoom` to the poles' extent; `highlight` the
     * index of a desired pole to ring (negative: none). Returns the layout `{plot, x, y,
     * legend}` in device pixels, for dragging poles, with `unstable`: the achieved poles it
     * marked as on or outside the unit circle (`[{label, re, im, modulus}]`). `previous` holds
     * the poles before the last edit as `re, im` pairs, drawn as ghosts (empty: none);
     * `markerScale` enlarges the markers (1: plain). The layout also carries `markerPx`, the
     * selected solve's dot size in device pixels, and `ghosts`, how many ghosts were drawn.
     */
    drawPoleMap(canvas: HTMLCanvasElement, sub: number, zoom: boolean, highlight: number, dpr: number, previous: Float64Array | number[], marker_scale: number): any;
    /**
     * Draws θb(t) of every gain of the last validation on the nonlinear robot; the linear
     * model's response dashed for the labels in `dashed` (comma-separated). Returns the layout.
     */
    drawResponses(canvas: HTMLCanvasElement, dashed: string, dpr: number): any;
    /**
     * Draws the robot animation (side view and top view) at sample `position` of `source`
     * (`experiment`: the true states of the last run; `validation`: run `run` of the last
     * validation); a fractional position interpolates between two samples. A position past the
     * end shows the last sample.
     */
    drawRobot(canvas: HTMLCanvasElement, source: string, run: number, position: number, dpr: number): any;
    /**
     * One of the paper's figures of the last result as SVG (`fig2-noise.svg` …
     * `fig5-poles.svg`; what `ddpp figures` writes).
     */
    figureSvg(name: string): string;
    /**
     * The frames of an animation source: `experiment` (the samples of the last run's record)
     * or `validation` (the samples of the horizon; with `run`, the samples of that run, which
     * end just past its fall when the robot fell: the animation stops with the body down).
     */
    frameCount(source: string, run?: number | null): number;
    /**
     * A lab with empty caches.
     */
    constructor();
    /**
     * The same panel (or pole map: `kind` = `poles`, `index` = subsystem) as SVG of
     * `width` × `height` CSS pixels, from the same drawing code (the page's "SVG" export).
     */
    panelSvg(kind: string, index: number, width: number, height: number, zoom: boolean): string;
    /**
     * The last result in the CLI's `run` shape, as JSON text (the page's "result (JSON)" export).
     */
    resultJson(): string;
    /**
     * Runs the pipeline like [`PageLab::run`], but returns the time series as flat `Float64Array`s
     * (sample-major: `states[k * 6 + i]` is state i at sample k; `inputs`, `excitation`: 2 per
     * sample) instead of arrays of rows. Copying a typed array is a memcpy, where parsing
     * ~15 000 numbers as JSON costs milliseconds: this is the call the page makes on every
     * redraw. Everything else has the same shape as [`PageLab::run`].
     */
    runFast(config: any): any;
    /**
     * Runs the pipeline for a configuration object (missing fields take their defaults, unknown
     * fields are rejected) and returns the result object.
     */
    run(config: any): any;
    /**
     * How many times the robot has been integrated (the cache's effect, for tests).
     */
    simulations(): number;
    /**
     * Gain number `index` of [`PageLab::validation_plan`] on the nonlinear robot: `{label, kind,
     * gains, samples, states: Float64Array}` (6 states per sample, sample-major, until the end
     * of the horizon or the fall). Keeps nothing: the page's lab takes the runs with
     * [`PageLab::adopt_validation`].
     */
    validateGain(settings: any, index: number): any;
    /**
     * Every gain of the last result on the nonlinear robot (see
     * [`crate::studies::validate_gains`]); `settings` as `{tiltDeg, horizon, boundDeg}`.
     * Returns `{settings, samples, runs: [{label, kind, gains, verdict, samples}], skipped}`;
     * the trajectories stay in the lab for [`PageLab::draw_responses`], [`PageLab::draw_robot`] and
     * [`PageLab::validation_svg`].
     */
    validate(settings: any): any;
    /**
     * What [`PageLab::validate`] would run for the last result, without running it: `{settings,
     * samples, total, labels, skipped}` (`samples`: of the time axis; `total`: the gains, in the
     * order of `labels`). Cheap; refuses bad settings as `validate` does, naming
     * `validation.<field>`.
     */
    validationPlan(settings: any): any;
    /**
     * The validation figure as SVG (`validation.svg`, what the CLI's `validate --svg` writes):
     * the responses, the linear ones dashed for `dashed`, and frames of the robot under `focus`
     * (empty: the first that fell, or the first identified gain).
     */
    validationSvg(dashed: string, focus: string): string;
}

/**
 * Collects a Monte Carlo study as its workers report, and summarises what has arrived.
 */
export class MonteCarlo {
    free(): void;
    [Symbol.dispose](): void;
    /**
     * Adds a worker's record (`meta` as [`run_seeds`] returns it, its `data`); returns the
     * number of seeds so far.
     */
    add(meta: any, data: Float64Array | number[]): number;
    /**
     * Draws the cloud of achieved poles eig(A + BF̂) of subsystem `sub` over the seeds against
     * the desired poles (`zoom` to the clouds). Returns the layout.
     */
    drawCloud(canvas: HTMLCanvasElement, sub: number, zoom: boolean, dpr: number): any;
    /**
     * Draws the distribution over the seeds of metric `k` (0 δλ(Ad), 1 ΔA, 2 ΔB, 3 δλ(A),
     * 4 ΔG) of subsystem `sub`, a row per solve; the current run's values marked when `lab`'s
     * last run is of this configuration, Table 2's when the setting is the paper's. Returns
     * the layout.
     */
    drawDistribution(canvas: HTMLCanvasElement, sub: number, k: number, lab: Lab, dpr: number): any;
    /**
     * A study of `config` varying `vary`.
     */
    constructor(config: any, vary: string);
    /**
     * The summary of the seeds so far (the CLI's `montecarlo --json` shape).
     */
    summary(): any;
    /**
     * `montecarlo.svg` (the distributions) or `montecarlo-poles.svg` (the clouds), as the CLI's
     * `montecarlo --svg` writes them.
     */
    svg(name: string, lab: Lab): string;
}

/**
 * Collects a sweep as its workers report, and summarises what has arrived.
 */
export class Sweep {
    free(): void;
    [Symbol.dispose](): void;
    /**
     * Adds a worker's record for value number `index`; refuses runs beyond
     * [`crate::schema::MAX_SWEEP_RUNS`] in all.
     */
    add(index: number, meta: any, data: Float64Array | number[]): void;
    /**
     * Draws metric `k` (0 δλ(Ad), 1 ΔA, 4 ΔG, …) of subsystem `sub` along the sweep: median
     * and 10–90 % band per solve, the best and the current setting marked. Returns the layout.
     */
    draw(canvas: HTMLCanvasElement, sub: number, k: number, dpr: number): any;
    /**
     * A sweep of `config` along `axis` over `values`.
     */
    constructor(config: any, axis: string, values: Float64Array | number[]);
    /**
     * The summary of the seeds so far (the CLI's `sweep --json` shape).
     */
    summary(): any;
    /**
     * The sweep figure as SVG (what the CLI's `sweep --svg` writes).
     */
    svg(): string;
}

/**
 * The same chart as SVG of `width` × `height` CSS pixels, from the same drawing code (the
 * page's "SVG" export).
 */
export function chartSvg(spec: any, width: number, height: number): string;

/**
 * A desired pole pair typed as a continuous mode (see [`crate::design::damped_pair`]): damping
 * ratio `zeta`, natural frequency `wn` (rad/s) or else the settling time `settling` (s), for the
 * sampling period `period` (s). Returns a `Float64Array` `[s1.re, s1.im, s2.re, s2.im, z1.re,
 * z1.im, z2.re, z2.im, ωn]` (no serde: the lab module's size); a bad value is refused naming
 * `damping.zeta`, `damping.wn` or `damping.settling`.
 */
export function dampedPair(zeta: number, wn: number | null | undefined, settling: number | null | undefined, period: number): any;

/**
 * Decodes a location hash into `{config, presetId}` against the configuration's allow-list
 * (see [`crate::urlstate`]); throws an `Error` naming the link or the setting.
 */
export function decodeHash(hash: string): any;

/**
 * `n` default desired poles as `[[re, im], …]` (distinct, real, inside the unit circle).
 */
export function defaultPoles(n: number): any;

/**
 * The default configuration (Table 2 column (d)).
 */
export function defaults(): any;

/**
 * Draws a chart specification (see [`crate::figures::spec::Chart`]; an object or its JSON
 * text) on `canvas` (its backing store sized by the page for `dpr`). Returns the layout
 * `{plot, x, y, legend}` in device pixels, with `unstable`: the achieved poles a pole map
 * marked as on or outside the unit circle (`[{label, re, im, modulus}]`, empty for a time
 * series).
 */
export function drawChart(canvas: HTMLCanvasElement, spec: any, dpr: number): any;

/**
 * The hash (without `#`) for a configuration: `preset=ID`, or its differences from the
 * defaults.
 */
export function encodeHash(config: any, preset_id?: string | null): string;

/**
 * A fresh random seed from the browser's `crypto.getRandomValues` (through getrandom), for the
 * "new" buttons; the page shows it so that the run can be reproduced.
 */
export function freshSeed(): number;

/**
 * The values of a noise sweep, logarithmically spaced (the CLI's `--noise-scale LOW..HIGH:STEPS`).
 */
export function noiseValues(low: number, high: number, steps: number): Float64Array;

/**
 * The own-data settings beyond the columns, window, poles and method, with their defaults and
 * ranges, for the page's form (see [`crate::identify::OwnSettings`]).
 */
export function ownSettings(): any;

/**
 * The paper's Table 2 values as `{columns, metrics, values}`: `values[c][k]` is metric
 * `metrics[k]` (the order of [`crate::studies::METRICS`]) of column `columns[c]`.
 */
export function paperTable(): any;

/**
 * Parses a typed pole list (`0.5, 0.3+0.2i, 0.3-0.2i`) into `[[re, im], …]`, checking that it
 * has `count` self-conjugate poles inside the unit circle. Errors name `field`.
 */
export function parsePoles(text: string, count: number, field: string): any;

/**
 * The six Table 2 presets `{id, label, description, config}`.
 */
export function presets(): any;

/**
 * The robot's parameters and presets as the page offers them, for `config`'s sampling period,
 * nominal divisor and initial gain: `{parameters: [{key, symbol, name, unit}], presets: [{id,
 * label, description, robot, initialGain, gainSource, trueSpectralRadius}]}`.
 */
export function robotPresets(config: any): any;

/**
 * One worker's share of a Monte Carlo study: seeds `from .. to` of `config` varying `vary`
 * (`noise`, `excitation` or `both`), as `{solves, labels, poleCounts, indices, failedRuns,
 * data: Float64Array}` (see [`crate::studies::Outcomes`]).
 */
export function runSeeds(config: any, vary: string, from: number, to: number): any;

/**
 * The names, labels and limits the page shows and checks before it asks (see
 * [`crate::schema::schema_json`]): states, metrics, Table 2's rows, estimators, panels, the studies'
 * limits, the validation's ranges and the own-data file's limits. The page reads it once.
 */
export function schema(): any;

/**
 * Installs the panic hook (a panic would otherwise show as "unreachable" with no message).
 */
export function start(): void;

/**
 * One worker's share of a sweep: seeds `from .. to` at every value of `values` along `axis`
 * (`prefilterOrder` or `noiseScale`); an array of records, one per value.
 */
export function sweepChunk(config: any, axis: string, values: Float64Array | number[], from: number, to: number): Array<any>;

/**
 * Validates a configuration; throws an `Error` naming the first bad field.
 */
export function validateConfig(config: any): void;

/**
 * The crate version.
 */
export function version(): string;

export type InitInput = RequestInfo | URL | Response | BufferSource | WebAssembly.Module;

export interface InitOutput {
    readonly memory: WebAssembly.Memory;
    readonly __wbg_lab_free: (a: number, b: number) => void;
    readonly __wbg_montecarlo_free: (a: number, b: number) => void;
    readonly __wbg_sweep_free: (a: number, b: number) => void;
    readonly chartSvg: (a: any, b: number, c: number) => [number, number, number, number];
    readonly dampedPair: (a: number, b: number, c: number, d: number, e: number, f: number) => [number, number, number];
    readonly decodeHash: (a: number, b: number) => [number, number, number];
    readonly defaultPoles: (a: number) => [number, number, number];
    readonly defaults: () => [number, number, number];
    readonly drawChart: (a: any, b: any, c: number) => [number, number, number];
    readonly encodeHash: (a: any, b: number, c: number) => [number, number, number, number];
    readonly freshSeed: () => [number, number, number];
    readonly lab_adoptValidation: (a: number, b: any, c: number, d: number, e: any) => [number, number, number];
    readonly lab_csv: (a: number) => [number, number, number, number];
    readonly lab_drawPanel: (a: number, b: any, c: number, d: number, e: number, f: number) => [number, number, number];
    readonly lab_drawPoleMap: (a: number, b: any, c: number, d: number, e: number, f: number, g: number, h: number, i: number) => [number, number, number];
    readonly lab_drawResponses: (a: number, b: any, c: number, d: number, e: number) => [number, number, number];
    readonly lab_drawRobot: (a: number, b: any, c: number, d: number, e: number, f: number, g: number) => [number, number, number];
    readonly lab_figureSvg: (a: number, b: number, c: number) => [number, number, number, number];
    readonly lab_frameCount: (a: number, b: number, c: number, d: number) => [number, number, number];
    readonly lab_new: () => number;
    readonly lab_panelSvg: (a: number, b: number, c: number, d: number, e: number, f: number, g: number) => [number, number, number, number];
    readonly lab_resultJson: (a: number) => [number, number, number, number];
    readonly lab_run: (a: number, b: any) => [number, number, number];
    readonly lab_runFast: (a: number, b: any) => [number, number, number];
    readonly lab_simulations: (a: number) => number;
    readonly lab_validate: (a: number, b: any) => [number, number, number];
    readonly lab_validateGain: (a: number, b: any, c: number) => [number, number, number];
    readonly lab_validationPlan: (a: number, b: any) => [number, number, number];
    readonly lab_validationSvg: (a: number, b: number, c: number, d: number, e: number) => [number, number, number, number];
    readonly montecarlo_add: (a: number, b: any, c: number, d: number) => [number, number, number];
    readonly montecarlo_drawCloud: (a: number, b: any, c: number, d: number, e: number) => [number, number, number];
    readonly montecarlo_drawDistribution: (a: number, b: any, c: number, d: number, e: number, f: number) => [number, number, number];
    readonly montecarlo_new: (a: any, b: number, c: number) => [number, number, number];
    readonly montecarlo_summary: (a: number) => [number, number, number];
    readonly montecarlo_svg: (a: number, b: number, c: number, d: number) => [number, number, number, number];
    readonly noiseValues: (a: number, b: number, c: number) => [number, number, number, number];
    readonly ownSettings: () => [number, number, number];
    readonly paperTable: () => [number, number, number];
    readonly parsePoles: (a: number, b: number, c: number, d: number, e: number) => [number, number, number];
    readonly presets: () => [number, number, number];
    readonly robotPresets: (a: any) => [number, number, number];
    readonly runSeeds: (a: any, b: number, c: number, d: number, e: number) => [number, number, number];
    readonly schema: () => [number, number, number];
    readonly start: () => void;
    readonly sweepChunk: (a: any, b: number, c: number, d: number, e: number, f: number, g: number) => [number, number, number];
    readonly sweep_add: (a: number, b: number, c: any, d: number, e: number) => [number, number];
    readonly sweep_draw: (a: number, b: any, c: number, d: number, e: number) => [number, number, number];
    readonly sweep_new: (a: any, b: number, c: number, d: number, e: number) => [number, number, number];
    readonly sweep_summary: (a: number) => [number, number, number];
    readonly sweep_svg: (a: number) => [number, number, number, number];
    readonly validateConfig: (a: any) => [number, number];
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
