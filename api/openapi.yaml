openapi: 3.1.0
info:
  title: rotorphase
  description: 'Tonal noise of multirotors and the rotor phases that steer it: cached solutions, acoustic evaluations and optimisation jobs. Every error is an RFC 9457 problem document.'
  license:
    name: ''
  version: 0.1.0
paths:
  /healthz:
    get:
      tags:
      - operations
      summary: 'Liveness: the process answers.'
      operationId: healthz
      responses:
        '200':
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Health'
  /metrics:
    get:
      tags:
      - operations
      summary: Prometheus metrics (text exposition format).
      operationId: metrics_text
      responses:
        '200':
          description: Metrics
          content:
            text/plain:
              schema:
                type: string
  /readyz:
    get:
      tags:
      - operations
      summary: 'Readiness: the store answers and its migrations are applied.'
      operationId: readyz
      responses:
        '200':
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Health'
        '503':
          description: Store unreachable or not migrated
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
  /v1/cases:
    get:
      tags:
      - cases
      summary: The shipped cases.
      operationId: list_cases
      responses:
        '200':
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/CaseList'
  /v1/cases/{name}:
    get:
      tags:
      - cases
      summary: One shipped case with its TOML text.
      operationId: get_case
      parameters:
      - name: name
        in: path
        description: Shipped case name, e.g. quad_forward
        required: true
        schema:
          type: string
      responses:
        '200':
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/CaseDetail'
        '400':
          description: Malformed path
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '404':
          description: No such case
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
  /v1/flyovers:
    post:
      tags:
      - jobs
      summary: |-
        Submits a flyover job: 202 with its `Location` (a job like an optimisation's: poll it, follow
        its events, take its result, a `FlyoverReport`, from `/v1/jobs/{id}/result`). With an
        `Idempotency-Key`, the same key and body give the same job.
      operationId: create_flyover
      parameters:
      - name: Idempotency-Key
        in: header
        description: 'Makes retries safe: same key and body, same job'
        required: false
        schema:
          type:
          - string
          - 'null'
      requestBody:
        content:
          application/json:
            schema:
              $ref: '#/components/schemas/FlyoverJobRequest'
        required: true
      responses:
        '202':
          description: Queued (or the job of this idempotency key)
          headers:
            Location:
              schema:
                type: string
              description: The job
            Retry-After:
              schema:
                type: integer
                format: int64
                minimum: 0
              description: Seconds
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/JobView'
          links:
            GetJob:
              operationId: get_job
              parameters:
                id: $response.body#/id
            JobResult:
              operationId: job_result
              parameters:
                id: $response.body#/id
        '400':
          description: Malformed JSON
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '401':
          description: Missing or wrong bearer token
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '413':
          description: Body too large
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '415':
          description: Not JSON
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '422':
          description: Invalid request, or an idempotency key reused with another body
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '429':
          description: The queue is full
          headers:
            Retry-After:
              schema:
                type: integer
                format: int64
                minimum: 0
              description: Seconds
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
      security:
      - bearer: []
  /v1/jobs:
    get:
      tags:
      - jobs
      summary: The jobs, oldest first, optionally in one state.
      operationId: list_jobs
      parameters:
      - name: state
        in: query
        description: Only jobs in this state.
        required: false
        schema:
          $ref: '#/components/schemas/JobState'
      - name: page_size
        in: query
        description: Items per page, 1 to 100 (default 20).
        required: false
        schema:
          type: integer
          format: int32
          maximum: 100
          minimum: 1
      - name: page_token
        in: query
        description: 'The `next_page_token` of the previous page; empty or absent: the first page.'
        required: false
        schema:
          type: string
          pattern: ^(p[0-9a-f]{1,15})?$
      responses:
        '200':
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/JobList'
        '400':
          description: Malformed query (state, page_size, page_token)
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
    post:
      tags:
      - jobs
      summary: |-
        Submits an optimisation: 202 with its `Location`. With an `Idempotency-Key`, the same key and
        body give the same job; the same key with another body is refused (422).
      operationId: create_job
      parameters:
      - name: Idempotency-Key
        in: header
        description: 'Makes retries safe: same key and body, same job'
        required: false
        schema:
          type:
          - string
          - 'null'
      requestBody:
        content:
          application/json:
            schema:
              $ref: '#/components/schemas/JobRequest'
        required: true
      responses:
        '202':
          description: Queued (or the job of this idempotency key)
          headers:
            Location:
              schema:
                type: string
              description: The job
            Retry-After:
              schema:
                type: integer
                format: int64
                minimum: 0
              description: Seconds
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/JobView'
          links:
            CancelJob:
              operationId: cancel_job
              parameters:
                id: $response.body#/id
            DeleteJob:
              operationId: delete_job
              parameters:
                id: $response.body#/id
            GetJob:
              operationId: get_job
              parameters:
                id: $response.body#/id
            JobEvents:
              operationId: job_events
              parameters:
                id: $response.body#/id
            JobResult:
              operationId: job_result
              parameters:
                id: $response.body#/id
            JobTrials:
              operationId: job_trials
              parameters:
                id: $response.body#/id
        '400':
          description: Malformed JSON
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '401':
          description: Missing or wrong bearer token
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '413':
          description: Body too large
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '415':
          description: Not JSON
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '422':
          description: Invalid request, or an idempotency key reused with another body
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '429':
          description: The queue is full
          headers:
            Retry-After:
              schema:
                type: integer
                format: int64
                minimum: 0
              description: Seconds
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
      security:
      - bearer: []
  /v1/jobs/{id}:
    get:
      tags:
      - jobs
      summary: State, progress (evaluations done and budget) and best so far; `ETag` for conditional polls.
      operationId: get_job
      parameters:
      - name: id
        in: path
        description: Job id
        required: true
        schema:
          type: string
      - name: If-None-Match
        in: header
        description: 'An ETag of this job: 304 while unchanged'
        required: false
        schema:
          type:
          - string
          - 'null'
      responses:
        '200':
          headers:
            ETag:
              schema:
                type: string
              description: Changes with every change of the job
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/JobView'
          links:
            JobEvents:
              operationId: job_events
              parameters:
                id: $response.body#/id
            JobResult:
              operationId: job_result
              parameters:
                id: $response.body#/id
            JobTrials:
              operationId: job_trials
              parameters:
                id: $response.body#/id
        '304':
          description: Unchanged since the given ETag
        '400':
          description: Malformed path
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '404':
          description: No such job
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
    delete:
      tags:
      - jobs
      summary: Deletes a finished job with its trials and result.
      operationId: delete_job
      parameters:
      - name: id
        in: path
        description: Job id
        required: true
        schema:
          type: string
      responses:
        '204':
          description: Deleted
        '400':
          description: Malformed path
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '401':
          description: Missing or wrong bearer token
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '404':
          description: No such job
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '409':
          description: The job is not finished
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
      security:
      - bearer: []
  /v1/jobs/{id}/cancel:
    post:
      tags:
      - jobs
      summary: |-
        Cancels a job: a queued job at once (200), a running one after its current batch (202,
        `cancelling`, then `cancelled` with the best so far as its result).
      operationId: cancel_job
      parameters:
      - name: id
        in: path
        description: Job id
        required: true
        schema:
          type: string
      responses:
        '200':
          description: Cancelled
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/JobView'
        '202':
          description: Cancelling
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/JobView'
        '400':
          description: Malformed path
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '401':
          description: Missing or wrong bearer token
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '404':
          description: No such job
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '409':
          description: The job has finished
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
      security:
      - bearer: []
  /v1/jobs/{id}/events:
    get:
      tags:
      - jobs
      summary: |-
        Server-sent events: `job` with the job's state document on every change; the stream ends when
        the job is final or the server stops.
      operationId: job_events
      parameters:
      - name: id
        in: path
        description: Job id
        required: true
        schema:
          type: string
      responses:
        '200':
          description: An event stream of JobView documents
          content:
            text/event-stream:
              schema:
                $ref: '#/components/schemas/JobEvent'
        '400':
          description: Malformed path
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '404':
          description: No such job
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
  /v1/jobs/{id}/result:
    get:
      tags:
      - jobs
      summary: 'The result of a succeeded (or cancelled) job: best phases, fast and confirmed values, history.'
      operationId: job_result
      parameters:
      - name: id
        in: path
        description: Job id
        required: true
        schema:
          type: string
      responses:
        '200':
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/OptimiseReport'
        '400':
          description: Malformed path
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '404':
          description: No such job
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '409':
          description: Not finished, failed, or cancelled before any evaluation
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
  /v1/jobs/{id}/trials:
    get:
      tags:
      - jobs
      summary: Trials after evaluation `after`, in order (incremental polling for dashboards).
      operationId: job_trials
      parameters:
      - name: id
        in: path
        description: Job id
        required: true
        schema:
          type: string
      - name: after
        in: query
        description: Only trials with a larger evaluation number (default 0).
        required: false
        schema:
          type: integer
          format: int64
          minimum: 0
      - name: limit
        in: query
        description: Most trials returned, 1 to 10 000 (default 1000).
        required: false
        schema:
          type: integer
          format: int32
          maximum: 10000
          minimum: 1
      responses:
        '200':
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/TrialPage'
        '400':
          description: Malformed path or query (after, limit)
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '404':
          description: No such job
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
  /v1/solutions:
    get:
      tags:
      - solutions
      summary: The solutions, oldest first.
      operationId: list_solutions
      parameters:
      - name: page_size
        in: query
        description: Items per page, 1 to 100 (default 20).
        required: false
        schema:
          type: integer
          format: int32
          maximum: 100
          minimum: 1
      - name: page_token
        in: query
        description: 'The `next_page_token` of the previous page; empty or absent: the first page.'
        required: false
        schema:
          type: string
          pattern: ^(p[0-9a-f]{1,15})?$
      responses:
        '200':
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/SolutionList'
        '400':
          description: Malformed query (page_size, page_token)
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
    post:
      tags:
      - solutions
      summary: |-
        Trims the case and builds its isolated-rotor solutions and rotor fields: 200 with the cached
        solution when it exists, else 202 and its `Location` (poll it until `ready`).
      operationId: create_solution
      requestBody:
        content:
          application/json:
            schema:
              $ref: '#/components/schemas/SolutionRequest'
        required: true
      responses:
        '200':
          description: The solution exists
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/SolutionView'
          links:
            DeleteSolution:
              operationId: delete_solution
              parameters:
                id: $response.body#/id
            EvaluatePhases:
              operationId: evaluate
              parameters:
                id: $response.body#/id
            GetSolution:
              operationId: get_solution
              parameters:
                id: $response.body#/id
            SubmitJob:
              operationId: create_job
              requestBody:
                solution_id: $response.body#/id
        '202':
          description: Being built
          headers:
            Location:
              schema:
                type: string
              description: The solution
            Retry-After:
              schema:
                type: integer
                format: int64
                minimum: 0
              description: Seconds
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/SolutionView'
          links:
            DeleteSolution:
              operationId: delete_solution
              parameters:
                id: $response.body#/id
            EvaluatePhases:
              operationId: evaluate
              parameters:
                id: $response.body#/id
            GetSolution:
              operationId: get_solution
              parameters:
                id: $response.body#/id
            SubmitJob:
              operationId: create_job
              requestBody:
                solution_id: $response.body#/id
        '400':
          description: Malformed JSON
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '401':
          description: Missing or wrong bearer token
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '413':
          description: Body too large
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '415':
          description: Not JSON
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '422':
          description: Invalid case, grid or harmonics
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
      security:
      - bearer: []
  /v1/solutions/{id}:
    get:
      tags:
      - solutions
      summary: 'One solution: status, trim state, per-rotor loads, grids.'
      operationId: get_solution
      parameters:
      - name: id
        in: path
        description: Solution id
        required: true
        schema:
          type: string
      responses:
        '200':
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/SolutionView'
          links:
            EvaluatePhases:
              operationId: evaluate
              parameters:
                id: $response.body#/id
            SubmitJob:
              operationId: create_job
              requestBody:
                solution_id: $response.body#/id
        '400':
          description: Malformed path
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '404':
          description: No such solution
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
    delete:
      tags:
      - solutions
      summary: Deletes a solution and its cache; refused while it is built or used by a live job.
      operationId: delete_solution
      parameters:
      - name: id
        in: path
        description: Solution id
        required: true
        schema:
          type: string
      responses:
        '204':
          description: Deleted
        '400':
          description: Malformed path
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '401':
          description: Missing or wrong bearer token
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '404':
          description: No such solution
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '409':
          description: Being built or used by a live job
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
      security:
      - bearer: []
  /v1/solutions/{id}/evaluations:
    post:
      tags:
      - solutions
      summary: Metrics of one or many phase vectors by phase superposition (synchronous).
      operationId: evaluate
      parameters:
      - name: id
        in: path
        description: Solution id
        required: true
        schema:
          type: string
      requestBody:
        content:
          application/json:
            schema:
              $ref: '#/components/schemas/EvaluateRequest'
        required: true
      responses:
        '200':
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/EvaluationReport'
        '400':
          description: Malformed JSON or path
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '404':
          description: No such solution
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '409':
          description: The solution is being built or failed
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '413':
          description: Body too large
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '415':
          description: Not JSON
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '422':
          description: Bad grid, sector, phase vectors or limits
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
  /v1/solutions/{id}/grids/{grid}:
    get:
      tags:
      - solutions
      summary: |-
        Observer positions of one of a solution's grids, and the named sectors on it (the maps of
        evaluations and results are in this order).
      operationId: get_grid
      parameters:
      - name: id
        in: path
        description: Solution id
        required: true
        schema:
          type: string
      - name: grid
        in: path
        description: '`ground` or `hemisphere`'
        required: true
        schema:
          type: string
      responses:
        '200':
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/GridView'
        '400':
          description: Malformed path
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '404':
          description: No such solution, or it has no such grid
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '409':
          description: The solution is being built or failed
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
  /v1/solutions/{id}/listen:
    post:
      tags:
      - solutions
      summary: |-
        The pressure at one observer as a WAV file (16-bit PCM, mono, 44.1 kHz, the case's
        propagation applied), as `rotorphase listen` writes it; the header `X-Pa-Per-Full-Scale` gives
        the pressure of full scale (synchronous; the service: at most 30 s).
      operationId: listen
      parameters:
      - name: id
        in: path
        description: Solution id
        required: true
        schema:
          type: string
      - name: record
        in: query
        description: '`phased` (default) or `unsynchronised` (rotor k''s phase drifting at k·0.25 rev/s).'
        required: false
        schema:
          type: string
          pattern: ^(phased|unsynchronised)$
      requestBody:
        content:
          application/json:
            schema:
              $ref: '#/components/schemas/ListenRequest'
        required: true
      responses:
        '200':
          description: The record
          headers:
            X-Pa-Per-Full-Scale:
              schema:
                type: number
                format: double
              description: Pressure of a full-scale sample [Pa]
          content:
            audio/wav: {}
        '400':
          description: Malformed JSON or path or query (record)
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '404':
          description: No such solution
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '409':
          description: The solution is being built or failed
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '413':
          description: Body too large
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '415':
          description: Not JSON
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '422':
          description: Bad phases, observer or length
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
  /v1/studies:
    post:
      tags:
      - studies
      summary: |-
        Submits a study: every point validated as `POST /v1/jobs` validates a job (a point that fails
        refuses the whole study, naming it), then one job per point; 202 with the study.
      operationId: create_study
      requestBody:
        content:
          application/json:
            schema:
              $ref: '#/components/schemas/StudyRequest'
        required: true
      responses:
        '202':
          description: Every point queued as a job
          headers:
            Location:
              schema:
                type: string
              description: The study
            Retry-After:
              schema:
                type: integer
                format: int64
                minimum: 0
              description: Seconds
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/StudyView'
          links:
            GetStudy:
              operationId: get_study
              parameters:
                id: $response.body#/id
            StudyResults:
              operationId: study_results
              parameters:
                id: $response.body#/id
        '400':
          description: Malformed JSON
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '401':
          description: Missing or wrong bearer token
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '413':
          description: Body too large
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '415':
          description: Not JSON
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '422':
          description: No points, too many, or a point that is not a valid job (named)
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '429':
          description: The queue has no room for every point
          headers:
            Retry-After:
              schema:
                type: integer
                format: int64
                minimum: 0
              description: Seconds
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
      security:
      - bearer: []
  /v1/studies/{id}:
    get:
      tags:
      - studies
      summary: 'A study: its points, the state of each job and, once finished, each job''s figures.'
      operationId: get_study
      parameters:
      - name: id
        in: path
        description: Study id
        required: true
        schema:
          type: string
      responses:
        '200':
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/StudyView'
        '400':
          description: Malformed path
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '404':
          description: No such study
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
  /v1/studies/{id}/results.csv:
    get:
      tags:
      - studies
      summary: |-
        The study as a table: one row per point, its fields' columns (every key any point has), the
        job and its figures (dB), the best phases joined by `;` (deg).
      operationId: study_results
      parameters:
      - name: id
        in: path
        description: Study id
        required: true
        schema:
          type: string
      responses:
        '200':
          description: The table
          content:
            text/csv:
              schema:
                type: string
        '400':
          description: Malformed path
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '404':
          description: No such study
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
components:
  schemas:
    AreaSpec:
      type: object
      description: 'A fixed ground area (a school, a hospital): a disc on the ground.'
      required:
      - x_m
      - y_m
      - radius_m
      properties:
        x_m:
          type: number
          format: double
          description: Centre along the track, the path starting at 0 [m].
        y_m:
          type: number
          format: double
          description: Centre across the track, positive left [m].
        radius_m:
          type: number
          format: double
          description: Radius [m].
      additionalProperties: false
    CaseDetail:
      allOf:
      - $ref: '#/components/schemas/CaseSummary'
      - type: object
        required:
        - toml
        properties:
          toml:
            type: string
            description: The case file (TOML), units in every key.
    CaseList:
      type: object
      required:
      - cases
      properties:
        cases:
          type: array
          items:
            $ref: '#/components/schemas/CaseSummary'
    CaseSummary:
      type: object
      required:
      - name
      - description
      - kind
      - rotors
      - blades
      properties:
        name:
          type: string
        description:
          type: string
        kind:
          type: string
          description: '`vehicle` (trimmed in level flight) or `rig` (fixed pitch, hover).'
        rotors:
          type: integer
          minimum: 0
        blades:
          type: integer
          minimum: 0
    ConfirmModel:
      type: string
      description: The model of the confirm step.
      enum:
      - full
      - direct
    ConfirmOptions:
      type: object
      description: The options of the confirm step; every field optional.
      properties:
        model:
          oneOf:
          - $ref: '#/components/schemas/ConfirmModel'
            description: |-
              `full` (default: the free-wake vortex simulation, all rotors interacting; minutes) or
              `direct` (the time-domain FW-H of the same isolated-rotor loads; seconds).
          - type: 'null'
        revolutions:
          type:
          - integer
          - 'null'
          format: int32
          description: |-
            Revolution budget of the full confirm, 1 to 1000 (default 30); it stops earlier once the
            thrust is periodic.
          maximum: 1000
          minimum: 1
        step_deg:
          type:
          - number
          - 'null'
          format: double
          description: |-
            Rotor turn per time step of the full confirm [deg], at most 45 with 360/step a whole
            multiple of the blade count (default 10).
        sections:
          type:
          - integer
          - 'null'
          format: int32
          description: Lifting-line elements per blade of the full confirm, 4 to 100 (default 16).
          maximum: 100
          minimum: 4
        core_over_c75:
          type:
          - number
          - 'null'
          format: double
          description: |-
            Initial vortex core radius of the full confirm over the chord at 0.75 R, 0.001 to 10
            (default 0.8).
          maximum: 10
          minimum: 0.001
      additionalProperties: false
    ConfirmProgress:
      type: object
      description: Where the full confirm is.
      required:
      - revolution
      - revolutions
      properties:
        revolution:
          type: integer
          description: Revolutions simulated [-].
          minimum: 0
        revolutions:
          type: integer
          description: The revolution budget [-].
          minimum: 0
        change:
          type:
          - number
          - 'null'
          format: double
          description: |-
            Relative change of the revolution-mean thrust over the last revolution (NaN, serialised
            null, until the wake has reached its full length) [-].
        round:
          type:
          - integer
          - 'null'
          description: 'Refinement round of the simulation (1: at the fast optimum); null without refinement [-].'
          minimum: 0
    ConfirmRequest:
      oneOf:
      - type: boolean
        description: Whether to confirm, with the default options.
      - $ref: '#/components/schemas/ConfirmOptions'
        description: Confirm with these options (the others keep their defaults).
      description: 'The confirm step as asked: `true` (the full model with its defaults), `false`, or its options.'
    Confirmation:
      type: object
      description: The best phases re-evaluated by another model, beside the fast value.
      required:
      - model
      - model_description
      - sector_observers
      - fast_sector_mean_oaspl_db
      - confirmed_sector_mean_oaspl_db
      - difference_db
      properties:
        model:
          $ref: '#/components/schemas/ConfirmModel'
          description: The confirming model, `full` or `direct`.
        model_description:
          type: string
          description: What the model is, in words.
        sector_observers:
          type: integer
          description: Observers in the sector, over which both means are taken [-].
          minimum: 0
        fast_sector_mean_oaspl_db:
          type: number
          format: double
          description: Phase superposition of the cached fields (f32 harmonics), the optimiser's objective [dB].
        confirmed_sector_mean_oaspl_db:
          type: number
          format: double
          description: The confirming model [dB].
        difference_db:
          type: number
          format: double
          description: Confirmed minus fast [dB].
        full:
          oneOf:
          - $ref: '#/components/schemas/FullConfirmation'
            description: The full model's simulation and difference map; absent for `direct`.
          - type: 'null'
    ConstraintReport:
      type: object
      description: How a constraint stands at the returned phases, by direct evaluation of every observer it reads.
      required:
      - kind
      - constraint
      - limit_db
      - value_db
      - baseline_db
      - satisfied
      - observers
      - modelled_observers
      properties:
        kind:
          type: string
          description: '`max-outside`, `power` or `max-in`.'
        constraint:
          type: string
          description: The constraint as spelled in the request.
        limit_db:
          type: number
          format: double
          description: 'The limit: the loudest observer''s level [dB] or the sound power level [dB re 1 pW].'
        value_db:
          type: number
          format: double
          description: The quantity at the returned phases, same unit.
        baseline_db:
          type: number
          format: double
          description: The quantity with unsynchronised rotors, same unit.
        satisfied:
          type: boolean
          description: '`value_db` ≤ `limit_db`.'
        observers:
          type: integer
          description: Observers the quantity reads.
          minimum: 0
        modelled_observers:
          type: integer
          description: Of those, the ones that can reach the limit at some phases (the ones the search models).
          minimum: 0
    EvaluateRequest:
      type: object
      description: Phase vectors to evaluate on one grid of a solution, and what to report.
      required:
      - phases_deg
      properties:
        grid:
          type:
          - string
          - 'null'
          description: '`ground` or `hemisphere` (default: the solution''s first grid).'
        sector:
          type:
          - string
          - 'null'
          description: '`front` (default), `port`, `starboard` or `custom:CENTRE_DEG:HALF_WIDTH_DEG:RADIUS_M`.'
        phases_deg:
          type: array
          items:
            type: array
            items:
              type: number
              format: double
          description: |-
            One or many phase vectors [deg], one value per rotor (rotor 1 is the reference); the service
            takes at most 1000 per request.
          maxItems: 1000
          minItems: 1
        grid_metrics:
          type: boolean
          description: Also max, min, mean OASPL over the grid, mean dB(A), sound power (closed grids).
        map:
          type: boolean
          description: 'Also the OASPL at every observer (the service: at most 16 phase vectors).'
        spectra_at:
          type: array
          items:
            type: integer
            format: int32
            minimum: 0
          description: |-
            Also the spectra at these observer indices (the service: at most 16 observers and 16 phase
            vectors).
          maxItems: 16
      additionalProperties: false
    EvaluationReport:
      type: object
      description: |-
        The answer to an evaluation request (field names are a contract of `rotorphase evaluate --json`
        and of the service's evaluations, which are this one document).
      required:
      - solution_id
      - case
      - grid
      - sector
      - observers
      - sector_observers
      - baseline_sector_mean_oaspl_db
      - truncation_loss
      - results
      properties:
        solution_id:
          type: string
          description: The solution's content hash ([`super::request::ValidSolution::id`]).
        case:
          type: string
          description: The case's name.
        grid:
          type: string
          description: '`ground` or `hemisphere`.'
        sector:
          type: string
          description: The sector as the request named it.
        observers:
          type: integer
          description: Observers of the grid [-].
          minimum: 0
        sector_observers:
          type: integer
          description: Observers in the sector [-].
          minimum: 0
        baseline_sector_mean_oaspl_db:
          type: number
          format: double
          description: 'Unsynchronised: per observer the incoherent sum of the rotors'' mean squares [dB].'
        baseline_sound_power_w:
          type:
          - number
          - 'null'
          format: double
          description: Unsynchronised sound power, with grid metrics on a closed grid (the hemisphere) [W].
        baseline_oaspl_map_db:
          type:
          - array
          - 'null'
          items:
            type: number
            format: double
          description: |-
            Unsynchronised OASPL at every observer of the grid, when maps are asked for: the reference
            of a map of reductions [dB].
        truncation_loss:
          type: number
          format: double
          description: Largest share of any rotor's mean square outside the kept harmonics [-].
        results:
          type: array
          items:
            $ref: '#/components/schemas/Metrics'
          description: One per phase vector, in request order.
    FastRotorModel:
      type: string
      description: The single-rotor solutions the fast model superposes.
      enum:
      - bemt
      - vortex
    FlyoverJobRequest:
      type: object
      description: |-
        A flyover: the solution (exactly one of `solution_id`, `case` and `case_toml`; with a case it is
        solved and cached first) and the pass, as `rotorphase flyover` takes it.
      properties:
        grids:
          type:
          - array
          - 'null'
          items:
            $ref: '#/components/schemas/GridSpec'
          description: 'Grids to build the rotor fields on, at most one per kind (default: the 5 m ground plane).'
          maxItems: 2
          minItems: 1
        bpf_harmonics:
          type:
          - integer
          - 'null'
          format: int32
          description: BPF harmonics kept, 1 to 40 (default 20).
          maximum: 40
          minimum: 1
        rotor_model:
          oneOf:
          - $ref: '#/components/schemas/FastRotorModel'
            description: |-
              Single-rotor solutions the fast model superposes: `bemt` (default; blade elements, seconds
              for a build) or `vortex` (every rotor simulated alone with its free wake at the default
              vortex options, the thesis' isolated-rotor UPM solutions; a minute or more per build).
          - type: 'null'
        solution_id:
          type:
          - string
          - 'null'
          description: A solution made before.
        case:
          type:
          - string
          - 'null'
          description: A shipped case, solved (and cached) first.
          enum:
          - nasa_single
          - nasa_counter_0
          - nasa_counter_90
          - nasa_co_0
          - nasa_co_45
          - nasa_co_90
          - quad_forward
          - hexa_forward
          - octa_forward
          - quad_slow
          - quad_climb
          - quad_descent
          - quad_turn
          - hexa_turn
          - ring12_forward
          - ring18_forward
        case_toml:
          type:
          - string
          - 'null'
          description: An inline case file (TOML text), solved (and cached) first.
        flyover:
          $ref: '#/components/schemas/FlyoverRequest'
          description: 'The pass: phases or a schedule, path, microphones, area, schedule search.'
      additionalProperties: false
      oneOf:
      - required:
        - solution_id
        properties:
          solution_id:
            type: string
      - required:
        - case
        properties:
          case:
            type: string
      - required:
        - case_toml
        properties:
          case_toml:
            type: string
    FlyoverRequest:
      type: object
      description: A straight level pass of the vehicle at its trimmed state over microphones on the ground.
      properties:
        phases_deg:
          type:
          - array
          - 'null'
          items:
            type: number
            format: double
          description: 'Constant phases [deg], one per rotor (default: all 0); not with `schedule`.'
        schedule:
          oneOf:
          - $ref: '#/components/schemas/ScheduleSpec'
            description: Phases as a function of the position along the path; not with `phases_deg`.
          - type: 'null'
        length_m:
          type:
          - number
          - 'null'
          format: double
          description: Path length from x = 0 [m], a multiple of `spacing_m` (default 600).
        spacing_m:
          type:
          - number
          - 'null'
          format: double
          description: Microphone spacing and the vehicle's step [m], 1 to 50 (default 10).
        half_width_m:
          type:
          - number
          - 'null'
          format: double
          description: Microphones from −half_width to +half_width across the track [m] (default 150).
        height_m:
          type:
          - number
          - 'null'
          format: double
          description: |-
            Height of the vehicle centre above the microphones [m], 1 to 10 000 (default 150, the
            thesis' plane). A case's ground stays at its `height_m` in the vehicle frame.
        area:
          oneOf:
          - $ref: '#/components/schemas/AreaSpec'
            description: A ground area whose mean SEL the report gives, and that `optimise_segments` minimises.
          - type: 'null'
        optimise_segments:
          type:
          - integer
          - 'null'
          format: int32
          description: |-
            Optimise a schedule of this many equal segments for the area's mean SEL (needs `area`),
            beside the best constant phases; the report's points are then the schedule's.
          maximum: 32
          minimum: 1
        seed:
          type:
          - integer
          - 'null'
          format: int64
          description: Seed of the schedule search's random starts (default 0).
          minimum: 0
      additionalProperties: false
    FullConfirmation:
      type: object
      description: The full simulation behind a confirmation.
      required:
      - sections
      - step_deg
      - max_revolutions
      - termination
      - revolutions
      - warnings
      - difference_map_db
      - sector_difference_min_db
      - sector_difference_max_db
      - sector_difference_mean_db
      - baseline_sector_mean_oaspl_db
      - reduction_db
      properties:
        sections:
          type: integer
          description: Lifting-line elements per blade [-].
          minimum: 0
        step_deg:
          type: number
          format: double
          description: Rotor turn per time step [deg].
        max_revolutions:
          type: integer
          description: The revolution budget [-].
          minimum: 0
        termination:
          type: string
          description: |-
            `periodic` (converged), `budget` (the revolutions were spent first) or `stopped` (a cancel
            stopped it between revolutions: the loads are those of the last revolutions simulated).
        revolutions:
          type: integer
          description: Revolutions simulated [-].
          minimum: 0
        last_change:
          type:
          - number
          - 'null'
          format: double
          description: Last relative change of the revolution-mean thrust (null until the wake was full) [-].
        warnings:
          type: array
          items:
            type: string
          description: Non-fatal findings of the simulation.
        difference_map_db:
          type: array
          items:
            type: number
            format: double
          description: |-
            Per observer of the grid (the optimisation's grid, in its order): full minus fast OASPL at
            the best phases [dB].
        sector_difference_min_db:
          type: number
          format: double
          description: Least of the difference map over the sector's observers [dB].
        sector_difference_max_db:
          type: number
          format: double
          description: Greatest of the difference map over the sector's observers [dB].
        sector_difference_mean_db:
          type: number
          format: double
          description: Mean of the difference map over the sector's observers [dB].
        isolated_sector_mean_oaspl_db:
          type:
          - number
          - 'null'
          format: double
          description: |-
            Sector mean OASPL of every rotor simulated alone (its own free wake, the trim state's
            collective and interference inflow) and superposed at the best phases, null when a cancel
            stopped the confirm [dB]. Full minus this is the interaction of rotors and wakes alone, the
            comparison the thesis made; full minus fast adds the rotor model. With the `vortex` rotor
            model the fast model is this superposition, and this is its value.
        interaction_db:
          type:
          - number
          - 'null'
          format: double
          description: 'Full minus isolated sector mean: the interaction alone [dB].'
        baseline_sector_mean_oaspl_db:
          type: number
          format: double
          description: |-
            The full model's unsynchronised sector mean: per observer the incoherent sum of the
            simulated rotors' mean squares (the thesis' estimate of the unsynchronised vehicle from the
            same simulation) [dB].
        reduction_db:
          type: number
          format: double
          description: 'Its baseline minus its value at the best phases: the reduction the full model confirms [dB].'
    GridMetrics:
      type: object
      description: Figures of one phase vector over every observer of the grid.
      required:
      - max_oaspl_db
      - min_oaspl_db
      - mean_oaspl_db
      - mean_oaspl_a_db
      properties:
        max_oaspl_db:
          type: number
          format: double
          description: Greatest OASPL [dB].
        min_oaspl_db:
          type: number
          format: double
          description: Least OASPL [dB].
        mean_oaspl_db:
          type: number
          format: double
          description: Mean of the observers' OASPL in dB (not of their mean squares) [dB].
        mean_oaspl_a_db:
          type: number
          format: double
          description: Mean of the observers' A-weighted OASPL [dB(A)].
        sound_power_w:
          type:
          - number
          - 'null'
          format: double
          description: Closed grids only (the hemisphere) [W].
    GridSpec:
      oneOf:
      - type: object
        description: The thesis ground plane, 450 m × 300 m, 150 m below; `spacing_m` 5 gives 91 × 61 points.
        required:
        - kind
        properties:
          spacing_m:
            type: number
            format: double
            description: Point spacing [m], 5 to 150 (default 5).
          kind:
            type: string
            enum:
            - ground
      - type: object
        description: The 14.5 m hemisphere below the vehicle; `step_deg` 5 gives 19 rings × 72 meridians.
        required:
        - kind
        properties:
          step_deg:
            type: number
            format: double
            description: Ring and meridian spacing [deg], a divisor of 90 between 5 and 45 (default 5).
          kind:
            type: string
            enum:
            - hemisphere
      description: An observer grid moving with the vehicle, by kind and resolution.
    GridView:
      type: object
      description: 'A solution''s observer grid: every observer''s position and the named sectors on it.'
      required:
      - solution_id
      - grid
      - spec
      - observers
      - positions_m
      - sectors
      properties:
        solution_id:
          type: string
          description: The solution's id.
        grid:
          type: string
          description: '`ground` or `hemisphere`.'
        spec:
          $ref: '#/components/schemas/GridSpec'
          description: Its kind and resolution.
        observers:
          type: integer
          description: Observers [-].
          minimum: 0
        positions_m:
          type: array
          items:
            type: array
            items:
              type: number
              format: double
          description: |-
            Position of every observer relative to the vehicle centre, local horizontal frame (x ahead,
            y to port, z up), in the order of every map and `spectra_at` index [m].
        sectors:
          type: array
          items:
            $ref: '#/components/schemas/SectorView'
          description: The named sectors, with the observers of this grid inside each.
    Health:
      type: object
      required:
      - status
      properties:
        status:
          type: string
          description: '`ok`.'
    HistoryEntry:
      type: object
      description: One objective evaluation of the search.
      required:
      - evaluation
      - phases_deg
      properties:
        evaluation:
          type: integer
          description: 1-based position in the history [-].
          minimum: 0
        phases_deg:
          type: array
          items:
            type: number
            format: double
          description: The phases evaluated, one per rotor, rotor 1 = 0, wrapped to [−180°/B, 180°/B) [deg].
        value_db:
          type:
          - number
          - 'null'
          format: double
          description: null when the evaluation failed.
        feasible:
          type:
          - boolean
          - 'null'
          description: Whether every constraint held; present with constraints and a successful evaluation.
        pareto_db:
          type:
          - number
          - 'null'
          format: double
          description: The trade-off's second objective; present with `pareto` and a successful evaluation [dB].
    JobBest:
      type: object
      required:
      - sector_mean_oaspl_db
      - phases_deg
      properties:
        sector_mean_oaspl_db:
          type: number
          format: double
        phases_deg:
          type: array
          items:
            type: number
            format: double
    JobEvent:
      type: object
      description: One server-sent event of a job's stream, as a client's parser sees it.
      required:
      - event
      - data
      properties:
        event:
          type: string
          description: 'The event''s name: `job`.'
          pattern: ^job$
        data:
          type: string
          description: The job's `JobView` document as JSON text.
    JobList:
      type: object
      required:
      - jobs
      properties:
        jobs:
          type: array
          items:
            $ref: '#/components/schemas/JobView'
        next_page_token:
          type:
          - string
          - 'null'
          description: Pass as `page_token` for the next page; absent on the last.
    JobProgress:
      type: object
      required:
      - evaluations
      - budget
      - phase
      properties:
        evaluations:
          type: integer
          format: int64
        budget:
          type: integer
          format: int64
        phase:
          type: string
          description: |-
            `search`, or `confirm` while the full confirm runs (then `confirm` tells where it is);
            `flyover` for a flyover job.
        confirm:
          oneOf:
          - $ref: '#/components/schemas/ConfirmProgress'
          - type: 'null'
    JobRequest:
      type: object
      description: |-
        An optimisation: the solution (exactly one of `solution_id`, `case` and `case_toml`; with a case
        it is solved and cached first), the sector, the method with its budget and seed, and the
        optional robustness and confirm steps. The flat `confirm_*` fields are deprecated aliases of the
        `confirm` object's, accepted for one release.
      properties:
        grids:
          type:
          - array
          - 'null'
          items:
            $ref: '#/components/schemas/GridSpec'
          description: 'Grids to build the rotor fields on, at most one per kind (default: the 5 m ground plane).'
          maxItems: 2
          minItems: 1
        bpf_harmonics:
          type:
          - integer
          - 'null'
          format: int32
          description: BPF harmonics kept, 1 to 40 (default 20).
          maximum: 40
          minimum: 1
        rotor_model:
          oneOf:
          - $ref: '#/components/schemas/FastRotorModel'
            description: |-
              Single-rotor solutions the fast model superposes: `bemt` (default; blade elements, seconds
              for a build) or `vortex` (every rotor simulated alone with its free wake at the default
              vortex options, the thesis' isolated-rotor UPM solutions; a minute or more per build).
          - type: 'null'
        grid:
          type:
          - string
          - 'null'
          description: 'The grid of the objective, `ground` or `hemisphere` (default: the solution''s first grid).'
        sector:
          type:
          - string
          - 'null'
          description: '`front` (default), `port`, `starboard` or `custom:CENTRE_DEG:HALF_WIDTH_DEG:RADIUS_M`.'
        method:
          oneOf:
          - $ref: '#/components/schemas/Method'
            description: The optimiser (default `gp`, a process per observer).
          - type: 'null'
        budget:
          type:
          - integer
          - 'null'
          format: int64
          description: |-
            Most evaluations (default: gp, gp_scalar, gp_harmonics, rbf 15·(N−1), random/de 1000·(N−1),
            exhaustive the 2° grid, multistart 100 000, lbfgs 20 000); the service allows at most 500
            for the surrogates (gp, gp_scalar, gp_harmonics, rbf) and 1 000 000 otherwise.
          minimum: 1
        seed:
          type:
          - integer
          - 'null'
          format: int64
          description: 'Seed of every random choice (default 0): the same seed gives the same history.'
          minimum: 0
        batch:
          type:
          - integer
          - 'null'
          format: int32
          description: Points per surrogate or random iteration, 1 to 64 (default 1).
          maximum: 64
          minimum: 1
        phase_error_deg:
          type:
          - number
          - 'null'
          format: double
          description: 'Phase-controller error σ, 0 to 180 [deg]: adds the robustness block.'
          maximum: 180
          minimum: 0
        samples:
          type:
          - integer
          - 'null'
          format: int32
          description: Monte Carlo samples of the robustness block, 1 to 100 000 (default 2000).
          maximum: 100000
          minimum: 1
        objective:
          oneOf:
          - $ref: '#/components/schemas/SectorMetric'
            description: |-
              What the search minimises over the sector: `mean` (default, the mean OASPL), `mean-a` (the
              mean dB(A)), `bpf` (the mean BPF band level) or `max` (a soft maximum of the OASPL).
          - type: 'null'
        robust_sigma_deg:
          type:
          - number
          - 'null'
          format: double
          description: |-
            Minimise the expected objective under a phase-controller error of this σ on every rotor,
            above 0 to 180 [deg], instead of the nominal sector mean (the result gains `robust`).
          maximum: 180
          exclusiveMinimum: 0
        robust_samples:
          type:
          - integer
          - 'null'
          format: int32
          description: Error draws the robust objective averages, common to every point, 1 to 1000 (default 64).
          maximum: 1000
          minimum: 1
        constraints:
          type:
          - array
          - 'null'
          items:
            type: string
          description: |-
            Limits the returned phases must respect, each `max-outside:DELTA_DB` (the loudest observer
            outside the sector at most the unsynchronised loudest + DELTA), `power:DELTA_DB` (the sound
            power through the solution's hemisphere at most the unsynchronised + DELTA) or
            `max-in:SECTOR:LEVEL_DB` (the loudest observer of SECTOR at most LEVEL); at most 8. The
            result gains `constraints` and `feasible`.
        pareto:
          type:
          - string
          - 'null'
          description: |-
            A second sector to trade the first against: the search returns the non-dominated set of
            the two sectors' objective (expected hypervolume improvement; method `gp`, batch 1; default
            budget 40·(N−1)); the result gains `pareto`.
        confirm:
          oneOf:
          - $ref: '#/components/schemas/ConfirmRequest'
            description: |-
              Re-evaluate the best phases after the search: `true` (the full model with its defaults),
              `false` (default) or the options `{model, revolutions, step_deg, sections}`.
          - type: 'null'
        confirm_model:
          oneOf:
          - $ref: '#/components/schemas/ConfirmModel'
            description: Deprecated alias of `confirm.model` (accepted for one release); implies `confirm`.
          - type: 'null'
        confirm_revolutions:
          type:
          - integer
          - 'null'
          format: int32
          description: Deprecated alias of `confirm.revolutions` (accepted for one release); implies `confirm`.
          deprecated: true
          maximum: 1000
          minimum: 1
        confirm_step_deg:
          type:
          - number
          - 'null'
          format: double
          description: Deprecated alias of `confirm.step_deg` (accepted for one release); implies `confirm`.
          deprecated: true
        confirm_sections:
          type:
          - integer
          - 'null'
          format: int32
          description: Deprecated alias of `confirm.sections` (accepted for one release); implies `confirm`.
          deprecated: true
          maximum: 100
          minimum: 4
        refine:
          oneOf:
          - $ref: '#/components/schemas/RefineRequest'
            description: |-
              After the confirm, the full model in the loop: `true` (4 rounds, 0.5 dB), `false` or
              `{rounds, tolerance_db}`; implies the full confirm (refused with `direct`). Default: `true`
              for a vehicle with the full confirm, `false` otherwise.
          - type: 'null'
        solution_id:
          type:
          - string
          - 'null'
          description: A solution made before.
        case:
          type:
          - string
          - 'null'
          description: A shipped case, solved (and cached) first.
          enum:
          - nasa_single
          - nasa_counter_0
          - nasa_counter_90
          - nasa_co_0
          - nasa_co_45
          - nasa_co_90
          - quad_forward
          - hexa_forward
          - octa_forward
          - quad_slow
          - quad_climb
          - quad_descent
          - quad_turn
          - hexa_turn
          - ring12_forward
          - ring18_forward
        case_toml:
          type:
          - string
          - 'null'
          description: An inline case file (TOML text), solved (and cached) first.
      additionalProperties: false
      oneOf:
      - required:
        - solution_id
        properties:
          solution_id:
            type: string
      - required:
        - case
        properties:
          case:
            type: string
      - required:
        - case_toml
        properties:
          case_toml:
            type: string
    JobState:
      type: string
      description: States of a job; `queued`, `running` and `cancelling` are live, the rest final.
      enum:
      - queued
      - running
      - cancelling
      - succeeded
      - failed
      - cancelled
    JobView:
      type: object
      required:
      - id
      - kind
      - state
      - solution_id
      - grid
      - sector
      - method
      - seed
      - confirm
      - progress
      - attempts
      - created_at_ms
      - updated_at_ms
      properties:
        id:
          type: string
        kind:
          type: string
          description: '`optimise` (`POST /v1/jobs`) or `flyover` (`POST /v1/flyovers`).'
        state:
          $ref: '#/components/schemas/JobState'
        solution_id:
          type: string
        grid:
          type: string
          description: The objective's grid; `flyover` for a flyover job.
        sector:
          type: string
        method:
          type: string
        seed:
          type: integer
          format: int64
          minimum: 0
        confirm:
          type: boolean
        confirm_model:
          oneOf:
          - $ref: '#/components/schemas/ConfirmModel'
            description: '`full` or `direct` when `confirm`.'
          - type: 'null'
        progress:
          $ref: '#/components/schemas/JobProgress'
        best:
          oneOf:
          - $ref: '#/components/schemas/JobBest'
            description: Best so far.
          - type: 'null'
        error:
          type:
          - string
          - 'null'
          description: Why the job failed.
        attempts:
          type: integer
          format: int64
          description: Starts by a worker; above 1 after a resume.
        worker:
          type:
          - string
          - 'null'
          description: |-
            The worker process holding the job (host, process id, random part), or the one that
            finished it; null while queued.
        created_at_ms:
          type: integer
          format: int64
        updated_at_ms:
          type: integer
          format: int64
    ListenRequest:
      type: object
      description: What to listen to.
      required:
      - observer_m
      properties:
        phases_deg:
          type:
          - array
          - 'null'
          items:
            type: number
            format: double
          description: 'Phases [deg], one per rotor (default: all 0).'
        observer_m:
          type: array
          items:
            type: number
            format: double
          description: |-
            The observer relative to the vehicle centre, local horizontal frame (x forward, y left, z
            up), each coordinate within 100 km [m]; in a pass, where it is when the vehicle is half-way
            through the record.
          maxItems: 3
          minItems: 3
        seconds:
          type:
          - number
          - 'null'
          format: double
          description: 'Record length [s], at least 0.1 (default 10; the service: at most 30).'
        pass:
          type: boolean
          description: |-
            A microphone fixed on the ground while the vehicle passes (forward flight), instead of an
            observer moving with the vehicle.
      additionalProperties: false
    Method:
      type: string
      description: |-
        The optimisation methods, spelled as the command line and the service take them (`gp`,
        `gp_scalar`, …): strum gives the names to parse and list, serde the same ones in JSON.
      enum:
      - gp
      - gp_scalar
      - rbf
      - random
      - de
      - exhaustive
      - multistart
      - lbfgs
      - gp_harmonics
    Metrics:
      type: object
      description: The metrics of one phase vector (field names are a contract).
      required:
      - phases_deg
      - sector_mean_oaspl_db
      properties:
        phases_deg:
          type: array
          items:
            type: number
            format: double
          description: Wrapped to [−180°/B, 180°/B).
        sector_mean_oaspl_db:
          type: number
          format: double
          description: Mean OASPL over the sector's observers at these phases, the optimiser's objective [dB].
        grid:
          oneOf:
          - $ref: '#/components/schemas/GridMetrics'
            description: Grid-wide figures, when asked for.
          - type: 'null'
        oaspl_map_db:
          type:
          - array
          - 'null'
          items:
            type: number
            format: double
          description: OASPL at every observer of the grid [dB], when asked for.
        spectra:
          type: array
          items:
            $ref: '#/components/schemas/Spectrum'
          description: The spectrum at each observer asked for, in request order; omitted when none was.
    OptimiseReport:
      type: object
      description: |-
        The optimisation result (field names are a contract of `rotorphase optimise --json` and of the
        service's job result).
      required:
      - case
      - grid
      - sector
      - sector_observers
      - method
      - rotor_model
      - seed
      - budget
      - best_phases_deg
      - objective
      - objective_db
      - baseline_objective_db
      - sector_mean_oaspl_db
      - baseline_sector_mean_oaspl_db
      - reduction_db
      - evaluations
      - termination
      - history
      - warnings
      properties:
        case:
          type: string
          description: The case's name.
        grid:
          type: string
          description: The objective's grid, `ground` or `hemisphere`.
        sector:
          type: string
          description: The sector as the request named it.
        sector_observers:
          type: integer
          description: Observers of the grid in the sector, over which the objective averages [-].
          minimum: 0
        method:
          type: string
          description: The optimiser, as the request spells it (`gp`, `gp_scalar`, …).
        rotor_model:
          $ref: '#/components/schemas/FastRotorModel'
          description: The single-rotor solutions the fast model (the optimiser's objective) superposes.
        seed:
          type: integer
          format: int64
          description: 'Seed of every random choice: the optimiser''s proposals and the robustness samples [-].'
          minimum: 0
        budget:
          type: integer
          description: Most objective evaluations, resolved (the method's default when the request named none) [-].
          minimum: 0
        best_phases_deg:
          type: array
          items:
            type: number
            format: double
          description: One per rotor, rotor 1 = 0, wrapped to [−180°/B, 180°/B).
        objective:
          $ref: '#/components/schemas/SectorMetric'
          description: What the search minimised (`mean`, `mean-a`, `bpf`, `max`).
        objective_db:
          type: number
          format: double
          description: The objective at the best phases, nominal (no phase error) [dB, dB(A) for `mean-a`].
        baseline_objective_db:
          type: number
          format: double
          description: The objective of the unsynchronised rotors (incoherent sums) [dB, dB(A) for `mean-a`].
        sector_mean_oaspl_db:
          type: number
          format: double
          description: |-
            Mean OASPL over the sector's observers at the best phases (the optimiser's value with the
            `mean` objective and no robust search) [dB].
        baseline_sector_mean_oaspl_db:
          type: number
          format: double
          description: 'Unsynchronised: per observer the incoherent sum of the rotors'' mean squares.'
        reduction_db:
          type: number
          format: double
          description: Baseline minus optimum [dB].
        evaluations:
          type: integer
          description: Objective evaluations in the history, failed and replayed ones included [-].
          minimum: 0
        termination:
          type: string
          description: |-
            Why the search stopped: `budget` (spent), `cancelled` or `exhausted` (the optimiser had
            nothing left to propose, as when an exhaustive grid is complete).
        history:
          type: array
          items:
            $ref: '#/components/schemas/HistoryEntry'
          description: Every objective evaluation, in order.
        warnings:
          type: array
          items:
            type: string
          description: Non-fatal findings of the optimiser and of a resumed run.
        robustness:
          oneOf:
          - $ref: '#/components/schemas/Robustness'
            description: |-
              The sector mean under phase-controller error; present when the request gave
              `phase_error_deg`.
          - type: 'null'
        robust:
          oneOf:
          - $ref: '#/components/schemas/RobustReport'
            description: |-
              The robust search: present when the request gave `robust_sigma_deg`. The history's values
              are then the robust objective; `sector_mean_oaspl_db` stays the nominal level at the best
              phases.
          - type: 'null'
        confirmation:
          oneOf:
          - $ref: '#/components/schemas/Confirmation'
            description: |-
              The best phases re-evaluated by the confirm model; absent without a confirm step, after a
              cancelled search and in the report a failed full confirm kept.
          - type: 'null'
        refinement:
          oneOf:
          - $ref: '#/components/schemas/Refinement'
            description: |-
              The full model in the loop after the confirm: every round, the returned phases and the
              full model's value there; present when the request asked for `refine`. When present, its
              `phases_deg` are the design the run returns and `best_phases_deg` the fast optimum.
          - type: 'null'
        constraints:
          type: array
          items:
            $ref: '#/components/schemas/ConstraintReport'
          description: |-
            Each constraint at the best phases, every observer it reads evaluated directly; present
            when the request gave `constraints`.
        feasible:
          type:
          - boolean
          - 'null'
          description: |-
            Whether the best phases satisfy every constraint; present with `constraints`. When false
            no evaluated point was feasible and `best_phases_deg` violates the limits least.
        pareto:
          type:
          - array
          - 'null'
          items:
            $ref: '#/components/schemas/ParetoPoint'
          description: |-
            The non-dominated evaluated points of the trade-off with the `pareto` sector, the first
            objective rising; present when the request gave `pareto`.
        pareto_summary:
          oneOf:
          - $ref: '#/components/schemas/ParetoReport'
            description: The trade-off's second sector, reference point and hypervolume; present with `pareto`.
          - type: 'null'
    OptimiseRequest:
      type: object
      description: An optimisation over a sector of a solution's grid; every field optional.
      properties:
        grid:
          type:
          - string
          - 'null'
          description: 'The grid of the objective, `ground` or `hemisphere` (default: the solution''s first grid).'
        sector:
          type:
          - string
          - 'null'
          description: '`front` (default), `port`, `starboard` or `custom:CENTRE_DEG:HALF_WIDTH_DEG:RADIUS_M`.'
        method:
          oneOf:
          - $ref: '#/components/schemas/Method'
            description: The optimiser (default `gp`, a process per observer).
          - type: 'null'
        budget:
          type:
          - integer
          - 'null'
          format: int64
          description: |-
            Most evaluations (default: gp, gp_scalar, gp_harmonics, rbf 15·(N−1), random/de 1000·(N−1),
            exhaustive the 2° grid, multistart 100 000, lbfgs 20 000); the service allows at most 500
            for the surrogates (gp, gp_scalar, gp_harmonics, rbf) and 1 000 000 otherwise.
          minimum: 1
        seed:
          type:
          - integer
          - 'null'
          format: int64
          description: 'Seed of every random choice (default 0): the same seed gives the same history.'
          minimum: 0
        batch:
          type:
          - integer
          - 'null'
          format: int32
          description: Points per surrogate or random iteration, 1 to 64 (default 1).
          maximum: 64
          minimum: 1
        phase_error_deg:
          type:
          - number
          - 'null'
          format: double
          description: 'Phase-controller error σ, 0 to 180 [deg]: adds the robustness block.'
          maximum: 180
          minimum: 0
        samples:
          type:
          - integer
          - 'null'
          format: int32
          description: Monte Carlo samples of the robustness block, 1 to 100 000 (default 2000).
          maximum: 100000
          minimum: 1
        objective:
          oneOf:
          - $ref: '#/components/schemas/SectorMetric'
            description: |-
              What the search minimises over the sector: `mean` (default, the mean OASPL), `mean-a` (the
              mean dB(A)), `bpf` (the mean BPF band level) or `max` (a soft maximum of the OASPL).
          - type: 'null'
        robust_sigma_deg:
          type:
          - number
          - 'null'
          format: double
          description: |-
            Minimise the expected objective under a phase-controller error of this σ on every rotor,
            above 0 to 180 [deg], instead of the nominal sector mean (the result gains `robust`).
          maximum: 180
          exclusiveMinimum: 0
        robust_samples:
          type:
          - integer
          - 'null'
          format: int32
          description: Error draws the robust objective averages, common to every point, 1 to 1000 (default 64).
          maximum: 1000
          minimum: 1
        constraints:
          type:
          - array
          - 'null'
          items:
            type: string
          description: |-
            Limits the returned phases must respect, each `max-outside:DELTA_DB` (the loudest observer
            outside the sector at most the unsynchronised loudest + DELTA), `power:DELTA_DB` (the sound
            power through the solution's hemisphere at most the unsynchronised + DELTA) or
            `max-in:SECTOR:LEVEL_DB` (the loudest observer of SECTOR at most LEVEL); at most 8. The
            result gains `constraints` and `feasible`.
        pareto:
          type:
          - string
          - 'null'
          description: |-
            A second sector to trade the first against: the search returns the non-dominated set of
            the two sectors' objective (expected hypervolume improvement; method `gp`, batch 1; default
            budget 40·(N−1)); the result gains `pareto`.
        confirm:
          oneOf:
          - $ref: '#/components/schemas/ConfirmRequest'
            description: |-
              Re-evaluate the best phases after the search: `true` (the full model with its defaults),
              `false` (default) or the options `{model, revolutions, step_deg, sections}`.
          - type: 'null'
        confirm_model:
          oneOf:
          - $ref: '#/components/schemas/ConfirmModel'
            description: Deprecated alias of `confirm.model` (accepted for one release); implies `confirm`.
          - type: 'null'
        confirm_revolutions:
          type:
          - integer
          - 'null'
          format: int32
          description: Deprecated alias of `confirm.revolutions` (accepted for one release); implies `confirm`.
          deprecated: true
          maximum: 1000
          minimum: 1
        confirm_step_deg:
          type:
          - number
          - 'null'
          format: double
          description: Deprecated alias of `confirm.step_deg` (accepted for one release); implies `confirm`.
          deprecated: true
        confirm_sections:
          type:
          - integer
          - 'null'
          format: int32
          description: Deprecated alias of `confirm.sections` (accepted for one release); implies `confirm`.
          deprecated: true
          maximum: 100
          minimum: 4
        refine:
          oneOf:
          - $ref: '#/components/schemas/RefineRequest'
            description: |-
              After the confirm, the full model in the loop: `true` (4 rounds, 0.5 dB), `false` or
              `{rounds, tolerance_db}`; implies the full confirm (refused with `direct`). Default: `true`
              for a vehicle with the full confirm, `false` otherwise.
          - type: 'null'
    ParetoPoint:
      type: object
      description: One non-dominated point of a trade-off.
      required:
      - phases_deg
      - objectives_db
      properties:
        phases_deg:
          type: array
          items:
            type: number
            format: double
          description: Every rotor's phase, rotor 1 at 0 [deg].
        objectives_db:
          type: array
          items:
            type: number
            format: double
          description: The objective on the sector, then on the `pareto` sector [dB].
    ParetoReport:
      type: object
      description: 'The trade-off between the sector and a second one: what the `pareto` points are measured on.'
      required:
      - sector
      - sector_observers
      - points
      - reference_db
      - hypervolume_db2
      properties:
        sector:
          type: string
          description: The second sector as requested.
        sector_observers:
          type: integer
          description: Its observers.
          minimum: 0
        points:
          type: integer
          description: Non-dominated points (feasible ones, with constraints) among the evaluations.
          minimum: 0
        reference_db:
          type: array
          items:
            type: number
            format: double
          description: 'The unsynchronised value of each objective: the reference point of `hypervolume_db2` [dB].'
        hypervolume_db2:
          type: number
          format: double
          description: Area the points dominate below the reference [dB²].
    Problem:
      type: object
      description: An RFC 9457 problem document.
      required:
      - type
      - title
      - status
      - detail
      properties:
        type:
          type: string
          description: Stable identifier of the error class, e.g. `urn:rotorphase:problem:not-found`.
        title:
          type: string
          description: Short summary of the class.
        status:
          type: integer
          format: int32
          description: The HTTP status code.
          minimum: 0
        detail:
          type: string
          description: What went wrong with this request.
    RefineOptions:
      type: object
      description: The options of the refinement; every field optional.
      properties:
        rounds:
          type:
          - integer
          - 'null'
          format: int32
          description: Most full simulations, the one at the fast optimum included, 1 to 20 (default 4).
          maximum: 20
          minimum: 1
        tolerance_db:
          type:
          - number
          - 'null'
          format: double
          description: |-
            The loop ends once the full model lies within this of the prediction and stops improving
            (default 0.5) [dB].
      additionalProperties: false
    RefineRequest:
      oneOf:
      - type: boolean
        description: Whether to refine, with the default options.
      - $ref: '#/components/schemas/RefineOptions'
        description: Refine with these options (the others keep their defaults).
      description: 'The refinement as asked: `true` (its defaults), `false`, or its options.'
    Refinement:
      type: object
      description: The refinement's rounds and the design it returns.
      required:
      - model
      - rounds_allowed
      - tolerance_db
      - rounds
      - replayed_rounds
      - warnings
      - stop
      - fixed_point
      - converged
      - phases_deg
      - predicted_sector_mean_oaspl_db
      - full_sector_mean_oaspl_db
      - full_baseline_sector_mean_oaspl_db
      - confirmed_reduction_db
      - fast_optimum_full_db
      - gain_over_fast_optimum_db
      - gain_over_better_start_db
      - final_model_checks
      - final_model
      - final_model_reason
      - model_comparison_points
      properties:
        model:
          type: string
          description: How the design was found, in words.
        rounds_allowed:
          type: integer
          description: The settings used.
          minimum: 0
        tolerance_db:
          type: number
          format: double
          description: '[`RefineSettings::tolerance_db`] [dB].'
        rounds:
          type: array
          items:
            $ref: '#/components/schemas/RefinementRound'
          description: Every full simulation, in order.
        replayed_rounds:
          type: integer
          description: Rounds taken from an interrupted run's checkpoints instead of simulated again [-].
          minimum: 0
        warnings:
          type: array
          items:
            type: string
          description: Non-fatal findings (a checkpoint the resumed run did not propose again).
        stop:
          type: string
          description: |-
            `agreement` (the full model held the corrected model's prediction within the tolerance and
            did not improve on the best), `local_optimum` (the corrected model saw no gain and no poll
            of ±5° on any relative phase improved the full model by 0.1 dB), `rounds` (the budget was
            spent first) or `stopped` (a cancel).
        fixed_point:
          type: boolean
          description: |-
            Whether the returned phases are a fixed point of the loop: the corrected model built from
            their own simulation sees no gain of 0.1 dB anywhere in its trust region, so it predicts its
            minimum at them, exactly the full model's value there.
        converged:
          type: boolean
          description: 'Whether the loop converged: `agreement`, `local_optimum` or a fixed point.'
        phases_deg:
          type: array
          items:
            type: number
            format: double
          description: 'The returned phases: the best of the full model, rotor 1 = 0, wrapped [deg].'
        predicted_sector_mean_oaspl_db:
          type: number
          format: double
          description: |-
            What the model that proposed the returned phases predicted for them, before they were
            simulated (round 1: the fast model; round 2: the isolated free-wake rotors) [dB].
        full_sector_mean_oaspl_db:
          type: number
          format: double
          description: The full model at the returned phases [dB].
        full_baseline_sector_mean_oaspl_db:
          type: number
          format: double
          description: The full model's unsynchronised baseline with the returned round's loads [dB].
        confirmed_reduction_db:
          type: number
          format: double
          description: Baseline minus value, both of the full model [dB].
        fast_optimum_full_db:
          type: number
          format: double
          description: The full model at the fast optimum (round 1) [dB].
        free_wake_optimum_full_db:
          type:
          - number
          - 'null'
          format: double
          description: |-
            The full model at the isolated free-wake rotors' optimum (round 2); null when the fast
            model already was they, or the run stopped first [dB].
        gain_over_fast_optimum_db:
          type: number
          format: double
          description: |-
            The full model at the returned phases minus at the fast optimum (round 1): what the
            refinement gained (≤ 0) [dB].
        gain_over_better_start_db:
          type: number
          format: double
          description: |-
            The full model at the returned phases minus the better of the two fast models' optima
            (rounds 1 and 2): ≤ 0 by construction [dB].
        final_model_checks:
          type: integer
          description: |-
            The final model, the corrected model built at the returned phases: the full simulations it
            predicted (its proposals and the ±5° polls) [-].
          minimum: 0
        final_model_max_error_db:
          type:
          - number
          - 'null'
          format: double
          description: The largest |full − predicted| over those checks; null without any [dB].
        final_model_gain_left_db:
          type:
          - number
          - 'null'
          format: double
          description: |-
            The gain the final model still predicts within its trust region (0: none): the returned
            value minus its minimum there; null after a stop [dB].
        cross_prediction_db:
          type:
          - number
          - 'null'
          format: double
          description: |-
            The returned phases predicted without their own simulation: by the corrected model of the
            nearest other round (its loads alone), a leave-one-out check of the model at the design;
            null with no other finished round [dB].
        cross_prediction_round:
          type:
          - integer
          - 'null'
          description: That round [-].
          minimum: 0
        cross_prediction_distance_deg:
          type:
          - number
          - 'null'
          format: double
          description: Its distance from the returned phases, the largest relative-phase difference [deg].
        final_model:
          type: string
          description: |-
            The model the loop would propose from the returned phases with: `corrected_model`, or
            `discrepancy_model` (the corrected model plus the discrepancy fitted to every full
            simulation) once a prediction of the loop missed by more than the tolerance and the
            discrepancy predicts the job's other simulations better.
        final_model_reason:
          type: string
          description: Why, with the measured figures.
        discrepancy_engaged_round:
          type:
          - integer
          - 'null'
          description: |-
            The first round of the loop whose full model missed its prediction by more than the
            tolerance; null when every one held [-].
          minimum: 0
        model_comparison_points:
          type: integer
          description: |-
            Full simulations the final model's two forms are compared on: every finished round but the
            returned one [-].
          minimum: 0
        corrected_model_rms_error_db:
          type:
          - number
          - 'null'
          format: double
          description: RMS of full − corrected model of the returned round over them; null without any [dB].
        discrepancy_model_rms_error_db:
          type:
          - number
          - 'null'
          format: double
          description: |-
            RMS of full − (corrected model + the discrepancy fitted without that simulation) over them,
            leave-one-out; null without any [dB].
    RefinementRound:
      type: object
      description: One full simulation of the refinement.
      required:
      - round
      - phases_deg
      - predicted_db
      - full_db
      - full_baseline_db
      - accepted
      - termination
      - revolutions
      properties:
        round:
          type: integer
          description: 1-based; round 1 simulates the fast optimum [-].
          minimum: 0
        proposed_by:
          type: string
          description: |-
            Who proposed the phases: `fast_optimum` (round 1), `free_wake_optimum` (round 2: the search
            on the isolated free-wake rotors), `corrected_model`, `discrepancy_model` or `poll` (see
            [`proposer`]).
        model_round:
          type:
          - integer
          - 'null'
          description: |-
            The round whose loads-corrected model predicted this one; null for the fast models'
            optima [-].
          minimum: 0
        phases_deg:
          type: array
          items:
            type: number
            format: double
          description: The phases simulated, rotor 1 = 0, wrapped to [−180°/B, 180°/B) [deg].
        predicted_db:
          type: number
          format: double
          description: |-
            What the model that proposed these phases predicted for them before they were simulated:
            the fast model (round 1), the isolated free-wake rotors (round 2), else the corrected model
            of round `model_round`, plus `discrepancy_db` [dB].
        discrepancy_db:
          type:
          - number
          - 'null'
          format: double
          description: |-
            The discrepancy included in `predicted_db`; null where the corrected model predicted alone
            [dB].
        full_db:
          type: number
          format: double
          description: The full model's sector mean there [dB].
        full_baseline_db:
          type: number
          format: double
          description: The full model's unsynchronised sector mean with the same loads [dB].
        accepted:
          type: boolean
          description: |-
            Whether these phases became the best of the full model so far (round 2: lower than round 1;
            later rounds: lower by more than 0.1 dB).
        trust_radius_deg:
          type:
          - number
          - 'null'
          format: double
          description: |-
            Half-width of the trust region the corrected model's proposal came from; null for the
            fast models' optima and for the ±5° polls of the full model [deg].
        termination:
          type: string
          description: '`periodic`, `budget` or `stopped`, as for the confirm.'
        revolutions:
          type: integer
          description: 'Revolutions simulated in this round (after a restart: since the restart) [-].'
          minimum: 0
        wall_s:
          type:
          - number
          - 'null'
          format: double
          description: |-
            Wall time of the round, the corrected model's fields included; null where the caller kept
            no clock [s].
    RobustReport:
      type: object
      description: What the robust search minimised and reached.
      required:
      - sigma_deg
      - samples
      - expected_db
      - searched_db
      - polish_evaluations
      properties:
        sigma_deg:
          type: number
          format: double
          description: Standard deviation of each rotor's phase-controller error the search assumed [deg].
        samples:
          type: integer
          description: Error draws averaged per evaluation, common to every point [-].
          minimum: 0
        expected_db:
          type: number
          format: double
          description: |-
            The robust objective at the returned phases: the objective averaged over the draws, an
            estimate of the expected level (the robustness block's independent Monte Carlo is the
            unbiased check) [dB].
        searched_db:
          type: number
          format: double
          description: The robust objective at the search's best point, before the polish [dB].
        polish_evaluations:
          type: integer
          description: |-
            Evaluations of the closing polish (Nelder–Mead from the search's best point, not in the
            history; 0 after a cancelled search) [-].
          minimum: 0
    Robustness:
      type: object
      description: Sector mean OASPL under controller error, seeded Monte Carlo (seed = the run's seed).
      required:
      - phase_error_deg
      - samples
      - optimum_mean_db
      - optimum_p90_db
      - baseline_mean_db
      - baseline_p90_db
      properties:
        phase_error_deg:
          type: number
          format: double
          description: Standard deviation σ of each rotor's phase-controller error, as requested [deg].
        samples:
          type: integer
          description: Monte Carlo samples of each of the two spreads [-].
          minimum: 0
        optimum_mean_db:
          type: number
          format: double
          description: Every rotor's phase off by an independent N(0, σ²) error from the optimum.
        optimum_p90_db:
          type: number
          format: double
          description: 90th percentile of the sector mean over the same perturbed samples [dB].
        baseline_mean_db:
          type: number
          format: double
          description: |-
            Every rotor's phase independent and uniform: the unsynchronised controller. Its mean of dB
            values lies below `baseline_sector_mean_oaspl_db`, the dB of the mean squares (Jensen).
        baseline_p90_db:
          type: number
          format: double
          description: 90th percentile of the sector mean over the same uniform samples [dB].
    ScheduleSpec:
      type: object
      description: 'A schedule as a request spells it: boundaries along the path and one phase vector per segment.'
      required:
      - boundaries_m
      - phases_deg
      properties:
        boundaries_m:
          type: array
          items:
            type: number
            format: double
          description: Positions along the path where the phases change, increasing inside (0, length) [m].
        phases_deg:
          type: array
          items:
            type: array
            items:
              type: number
              format: double
          description: One phase vector [deg] per segment, `boundaries_m` + 1 of them.
      additionalProperties: false
    SectorMetric:
      type: string
      description: What a search minimises over a sector's observers.
      enum:
      - mean
      - mean-a
      - bpf
      - max
    SectorView:
      type: object
      description: A circular sector on the ground, centred below the vehicle.
      required:
      - name
      - centre_deg
      - half_width_deg
      - radius_m
      - observers
      properties:
        name:
          type: string
          description: '`front`, `port` or `starboard`.'
        centre_deg:
          type: number
          format: double
          description: Azimuth of the centre line, 0 ahead, positive to port [deg].
        half_width_deg:
          type: number
          format: double
          description: Half the opening angle [deg].
        radius_m:
          type: number
          format: double
          description: Ground radius [m].
        observers:
          type: array
          items:
            type: integer
            minimum: 0
          description: Indices of this grid's observers inside it (the sector mean's observers) [-].
    SolutionList:
      type: object
      required:
      - solutions
      properties:
        solutions:
          type: array
          items:
            $ref: '#/components/schemas/SolutionView'
        next_page_token:
          type:
          - string
          - 'null'
          description: Pass as `page_token` for the next page; absent on the last.
    SolutionOptions:
      type: object
      description: 'How a solution is built from its case: grids, kept harmonics, single-rotor model.'
      properties:
        grids:
          type:
          - array
          - 'null'
          items:
            $ref: '#/components/schemas/GridSpec'
          description: 'Grids to build the rotor fields on, at most one per kind (default: the 5 m ground plane).'
          maxItems: 2
          minItems: 1
        bpf_harmonics:
          type:
          - integer
          - 'null'
          format: int32
          description: BPF harmonics kept, 1 to 40 (default 20).
          maximum: 40
          minimum: 1
        rotor_model:
          oneOf:
          - $ref: '#/components/schemas/FastRotorModel'
            description: |-
              Single-rotor solutions the fast model superposes: `bemt` (default; blade elements, seconds
              for a build) or `vortex` (every rotor simulated alone with its free wake at the default
              vortex options, the thesis' isolated-rotor UPM solutions; a minute or more per build).
          - type: 'null'
    SolutionRequest:
      type: object
      description: |-
        A case by shipped name or inline TOML (exactly one of `case` and `case_toml`), with the grids,
        harmonics and single-rotor model to build.
      properties:
        grids:
          type:
          - array
          - 'null'
          items:
            $ref: '#/components/schemas/GridSpec'
          description: 'Grids to build the rotor fields on, at most one per kind (default: the 5 m ground plane).'
          maxItems: 2
          minItems: 1
        bpf_harmonics:
          type:
          - integer
          - 'null'
          format: int32
          description: BPF harmonics kept, 1 to 40 (default 20).
          maximum: 40
          minimum: 1
        rotor_model:
          oneOf:
          - $ref: '#/components/schemas/FastRotorModel'
            description: |-
              Single-rotor solutions the fast model superposes: `bemt` (default; blade elements, seconds
              for a build) or `vortex` (every rotor simulated alone with its free wake at the default
              vortex options, the thesis' isolated-rotor UPM solutions; a minute or more per build).
          - type: 'null'
        case:
          type:
          - string
          - 'null'
          description: A shipped case (`GET /v1/cases`).
          enum:
          - nasa_single
          - nasa_counter_0
          - nasa_counter_90
          - nasa_co_0
          - nasa_co_45
          - nasa_co_90
          - quad_forward
          - hexa_forward
          - octa_forward
          - quad_slow
          - quad_climb
          - quad_descent
          - quad_turn
          - hexa_turn
          - ring12_forward
          - ring18_forward
        case_toml:
          type:
          - string
          - 'null'
          description: An inline case file (TOML text).
      additionalProperties: false
      oneOf:
      - required:
        - case
        properties:
          case:
            type: string
      - required:
        - case_toml
        properties:
          case_toml:
            type: string
    SolutionStatus:
      type: string
      description: Build state of a solution.
      enum:
      - building
      - ready
      - failed
    SolutionView:
      type: object
      required:
      - id
      - case
      - status
      - created_at_ms
      - updated_at_ms
      properties:
        id:
          type: string
          description: Content hash of the validated case, grids, harmonics and model version.
        case:
          type: string
        status:
          $ref: '#/components/schemas/SolutionStatus'
        summary:
          type:
          - object
          - 'null'
          description: 'Trim state, per-rotor loads, grids: once ready.'
        error:
          type:
          - string
          - 'null'
          description: Why the build failed.
        created_at_ms:
          type: integer
          format: int64
        updated_at_ms:
          type: integer
          format: int64
    Spectrum:
      type: object
      description: The kept harmonics at one observer.
      required:
      - observer
      - position_m
      - frequency_hz
      - spl_db
      properties:
        observer:
          type: integer
          description: Index of the observer in the grid, as requested [-].
          minimum: 0
        position_m:
          type: array
          items:
            type: number
            format: double
          description: The observer's position relative to the vehicle centre, local horizontal frame, x, y, z [m].
        frequency_hz:
          type: array
          items:
            type: number
            format: double
          description: Frequency of each kept order, the shaft orders B, 2B, …, M·B times the shaft frequency [Hz].
        spl_db:
          type: array
          items:
            type: number
            format: double
          description: 20·log10(|2P_n|/√2 / 20 µPa) per kept order [dB].
    StudyPoint:
      type: object
      description: 'One point of a study: its own fields, its job and the job''s result figures.'
      required:
      - index
      - fields
      - job_id
      properties:
        index:
          type: integer
          description: Position in the study, from 0 [-].
          minimum: 0
        fields:
          type: object
          description: The point's own fields (its axis values, or the fields given for it).
        job_id:
          type: string
        state:
          oneOf:
          - $ref: '#/components/schemas/JobState'
            description: The job's state; null when the job was deleted.
          - type: 'null'
        sector_mean_oaspl_db:
          type:
          - number
          - 'null'
          format: double
          description: Fast model at the best phases [dB].
        baseline_sector_mean_oaspl_db:
          type:
          - number
          - 'null'
          format: double
          description: Unsynchronised, fast model [dB].
        reduction_db:
          type:
          - number
          - 'null'
          format: double
          description: Baseline minus best, fast model [dB].
        best_phases_deg:
          type:
          - array
          - 'null'
          items:
            type: number
            format: double
          description: One per rotor [deg].
        confirmed_sector_mean_oaspl_db:
          type:
          - number
          - 'null'
          format: double
          description: The confirming model at the best phases, with a confirm [dB].
        refined_sector_mean_oaspl_db:
          type:
          - number
          - 'null'
          format: double
          description: The full model at the refined phases, with a refinement [dB].
        error:
          type:
          - string
          - 'null'
          description: Why the job failed.
    StudyRequest:
      type: object
      description: |-
        A study: `points` and the product of `axes`, each over `base`. A point is any set of fields
        of `POST /v1/jobs`; an axis or point key `case.SECTION.KEY` (e.g. `case.flight.speed_m_s`,
        `case.vehicle.adjacent_hub_distance_m`) sets that value in the point's case file instead (the
        point's `case` or `case_toml`), so speeds and geometries are axes too.
      properties:
        name:
          type: string
          description: A label, kept with the study.
        base:
          type: object
          description: Fields every point shares.
        points:
          type: array
          items:
            type: object
          description: Points given one by one, each an object of fields over `base`.
        axes:
          type: object
          description: |-
            A product: each key a field, each value the list of its values; every combination is a
            point (after `points`), the axes in the order given, the last varying fastest.
    StudyView:
      type: object
      description: A study and where its jobs stand.
      required:
      - id
      - name
      - points
      - states
      - finished
      - rows
      - created_at_ms
      properties:
        id:
          type: string
        name:
          type: string
        points:
          type: integer
          description: Points (one job each) [-].
          minimum: 0
        states:
          type: object
          description: Jobs per state (a deleted job counts as `deleted`).
        finished:
          type: boolean
          description: Every job has reached a final state (or was deleted).
        rows:
          type: array
          items:
            $ref: '#/components/schemas/StudyPoint'
          description: One row per point, in order.
        created_at_ms:
          type: integer
          format: int64
    TrialPage:
      type: object
      required:
      - job_id
      - trials
      - next_after
      - state
      properties:
        job_id:
          type: string
        trials:
          type: array
          items:
            $ref: '#/components/schemas/TrialView'
        next_after:
          type: integer
          format: int64
          description: Pass as `after` for the next trials.
        state:
          $ref: '#/components/schemas/JobState'
    TrialView:
      type: object
      required:
      - evaluation
      - iteration
      - phases_deg
      properties:
        evaluation:
          type: integer
          format: int64
        iteration:
          type: integer
          format: int64
        phases_deg:
          type: array
          items:
            type: number
            format: double
          description: The full phase vector, rotor 1 = 0 [deg].
        value_db:
          type:
          - number
          - 'null'
          format: double
          description: Sector mean OASPL; null when the evaluation failed.
        error:
          type:
          - string
          - 'null'
  securitySchemes:
    bearer:
      type: http
      scheme: bearer
tags:
- name: cases
  description: The shipped case files
- name: solutions
  description: Cached isolated-rotor solutions and their rotor fields
- name: jobs
  description: Phase optimisation jobs
- name: studies
  description: Lists and products of jobs, fanned out one job per point
- name: operations
  description: Health, readiness, metrics
