openapi: 3.0.3
info:
  title: engramd
  version: 0.1.0
  description: >
    The engram knowledge server (Kasaei et al., ICRA 2019): open-ended object
    categories, grasp affordances and grasp templates, taught and asked over
    HTTP/JSON by many robots. docs/api.md is the prose version of this file.
    Every write answer (teach, correct, delete, import, teaches by TrackID)
    carries the header X-Engram-Change, the id of its change in the
    knowledge base's change log; any request may send
    X-Engram-After-Change: N to be answered only once this replica has
    applied change N (at most --after-change-timeout-ms, then 503 with
    Retry-After and X-Engram-Applied-Change; a value that is not an integer
    >= 0 is a 400). docs/fleet.md.
servers:
  - url: http://127.0.0.1:8080
security:
  - bearer: []
tags:
  - name: service
  - name: categories
  - name: affordances
  - name: grasps
  - name: knowledge
  - name: tokens
  - name: scenes
  - name: console
    description: the web console's files (docs/web.md)
paths:
  /healthz:
    get:
      operationId: health
      tags: [service]
      summary: Liveness
      security: []
      responses:
        "200":
          description: up
          content:
            application/json:
              schema:
                type: object
                properties: {status: {type: string, enum: [ok]}}
        "400": {$ref: "#/components/responses/Error"}
        "500": {$ref: "#/components/responses/Error"}
        "503": {$ref: "#/components/responses/Error"}
  /readyz:
    get:
      operationId: ready
      tags: [service]
      summary: Readiness (caught up with the knowledge base's change log)
      security: []
      responses:
        "200":
          description: ready
          content:
            application/json:
              schema: {$ref: "#/components/schemas/Readiness"}
        "400": {$ref: "#/components/responses/Error"}
        "500": {$ref: "#/components/responses/Error"}
        "503":
          description: >
            still catching up (a Readiness body with status catching_up), or,
            as on every route, an X-Engram-After-Change not applied within
            its bound or a store that cannot answer (an Error body)
          content:
            application/json:
              schema:
                oneOf:
                  - {$ref: "#/components/schemas/Readiness"}
                  - {$ref: "#/components/schemas/Error"}
  /metrics:
    get:
      operationId: metrics
      tags: [service]
      summary: Prometheus metrics (requests, latencies, errors, knowledge counts)
      responses:
        "200":
          description: exposition format 0.0.4
          content:
            text/plain: {schema: {type: string}}
        "400": {$ref: "#/components/responses/Error"}
        "401": {$ref: "#/components/responses/Error"}
        "403": {$ref: "#/components/responses/Error"}
        "500": {$ref: "#/components/responses/Error"}
        "503": {$ref: "#/components/responses/Error"}
  /v1/info:
    get:
      operationId: info
      tags: [service]
      summary: Version, parameters, thresholds, limits, counts
      responses:
        "200":
          description: server information
          content:
            application/json:
              schema: {$ref: "#/components/schemas/Info"}
        "400": {$ref: "#/components/responses/Error"}
        "401": {$ref: "#/components/responses/Error"}
        "403": {$ref: "#/components/responses/Error"}
        "500": {$ref: "#/components/responses/Error"}
        "503": {$ref: "#/components/responses/Error"}
  /v1/recognize:
    post:
      operationId: recognize
      tags: [categories]
      summary: ask-category (role reader)
      requestBody:
        required: true
        content:
          application/json:
            schema: {$ref: "#/components/schemas/RecognizeRequest"}
      responses:
        "200":
          description: category, top posteriors, affordance
          content:
            application/json:
              schema: {$ref: "#/components/schemas/RecognizeResponse"}
        "400": {$ref: "#/components/responses/Error"}
        "401": {$ref: "#/components/responses/Error"}
        "403": {$ref: "#/components/responses/Error"}
        "413": {$ref: "#/components/responses/Error"}
        "500": {$ref: "#/components/responses/Error"}
        "503": {$ref: "#/components/responses/Error"}
  /v1/categories:
    get:
      operationId: listCategories
      tags: [categories]
      summary: Every category with its view and correction counts (role reader)
      responses:
        "200":
          description: categories
          content:
            application/json:
              schema: {$ref: "#/components/schemas/CategoryList"}
        "400": {$ref: "#/components/responses/Error"}
        "401": {$ref: "#/components/responses/Error"}
        "403": {$ref: "#/components/responses/Error"}
        "500": {$ref: "#/components/responses/Error"}
        "503": {$ref: "#/components/responses/Error"}
  /v1/categories/{name}:
    parameters:
      - $ref: "#/components/parameters/Name"
    get:
      operationId: getCategory
      tags: [categories]
      summary: One category and its views (role reader)
      responses:
        "200":
          description: the category
          content:
            application/json:
              schema: {$ref: "#/components/schemas/CategoryDetail"}
        "400": {$ref: "#/components/responses/Error"}
        "401": {$ref: "#/components/responses/Error"}
        "403": {$ref: "#/components/responses/Error"}
        "404": {$ref: "#/components/responses/Error"}
        "500": {$ref: "#/components/responses/Error"}
        "503": {$ref: "#/components/responses/Error"}
    delete:
      operationId: deleteCategory
      tags: [categories]
      summary: Delete a category and its views (role admin)
      responses:
        "200":
          description: deleted
          content:
            application/json:
              schema:
                type: object
                properties:
                  deleted: {type: string}
                  views_removed: {type: integer}
        "400": {$ref: "#/components/responses/Error"}
        "401": {$ref: "#/components/responses/Error"}
        "403": {$ref: "#/components/responses/Error"}
        "404": {$ref: "#/components/responses/Error"}
        "500": {$ref: "#/components/responses/Error"}
        "503": {$ref: "#/components/responses/Error"}
  /v1/categories/{name}/views:
    parameters:
      - $ref: "#/components/parameters/Name"
    get:
      operationId: categoryViews
      tags: [categories]
      summary: The newest stored views with thinned xyz32 points (role reader; the web console)
      parameters:
        - {name: limit, in: query, schema: {type: integer, minimum: 1, maximum: 50, default: 3}}
        - {name: points, in: query, schema: {type: integer, minimum: 1, maximum: 20000, default: 2000}}
      responses:
        "200":
          description: newest first
          content:
            application/json:
              schema:
                type: object
                properties:
                  name: {type: string}
                  views: {type: integer}
                  view_list:
                    type: array
                    items:
                      type: object
                      properties:
                        id: {type: integer}
                        points: {type: integer, description: points stored}
                        frame: {type: string, description: the coordinate frame the view was taught in}
                        correction: {type: boolean}
                        taught_by: {type: string}
                        taught_at: {type: string}
                        cloud:
                          description: >
                            The thinned points. Not a Cloud: "count" is no
                            field of a request's cloud (400), so drop it to
                            post the view back.
                          type: object
                          required: [frame, encoding, count, data]
                          properties:
                            frame: {type: string}
                            encoding: {type: string, enum: [xyz32]}
                            count: {type: integer}
                            data: {type: string, format: byte}
        "400": {$ref: "#/components/responses/Error"}
        "401": {$ref: "#/components/responses/Error"}
        "403": {$ref: "#/components/responses/Error"}
        "404": {$ref: "#/components/responses/Error"}
        "500": {$ref: "#/components/responses/Error"}
        "503": {$ref: "#/components/responses/Error"}
    post:
      operationId: teachView
      tags: [categories]
      summary: teach-category / correct-category (role teacher)
      requestBody:
        required: true
        content:
          application/json:
            schema: {$ref: "#/components/schemas/TeachViewRequest"}
      responses:
        "201":
          description: stored (durably) and learned
          content:
            application/json:
              schema: {$ref: "#/components/schemas/TeachViewResponse"}
        "400": {$ref: "#/components/responses/Error"}
        "401": {$ref: "#/components/responses/Error"}
        "403": {$ref: "#/components/responses/Error"}
        "413": {$ref: "#/components/responses/Error"}
        "500": {$ref: "#/components/responses/Error"}
        "503": {$ref: "#/components/responses/Error"}
  /v1/affordances:
    get:
      operationId: listAffordances
      tags: [affordances]
      summary: Affordance classes with instance and template counts (role reader)
      responses:
        "200":
          description: affordances
          content:
            application/json:
              schema:
                type: object
                properties:
                  affordances:
                    type: array
                    items:
                      type: object
                      properties:
                        name: {type: string}
                        instances: {type: integer}
                        grasp_templates: {type: integer}
                  instances: {type: integer}
                  unknown_rule: {type: string, enum: [absolute, relative_to_spread]}
                  unknown_threshold: {type: number}
        "400": {$ref: "#/components/responses/Error"}
        "401": {$ref: "#/components/responses/Error"}
        "403": {$ref: "#/components/responses/Error"}
        "500": {$ref: "#/components/responses/Error"}
        "503": {$ref: "#/components/responses/Error"}
  /v1/affordances/{name}/views:
    parameters:
      - $ref: "#/components/parameters/Name"
    post:
      operationId: teachAffordance
      tags: [affordances]
      summary: teach-affordance (role teacher)
      requestBody:
        required: true
        content:
          application/json:
            schema:
              type: object
              additionalProperties: false
              required: [cloud]
              properties:
                cloud: {$ref: "#/components/schemas/Cloud"}
                table_normal: {$ref: "#/components/schemas/Vec3"}
      responses:
        "201":
          description: stored and learned
          content:
            application/json:
              schema:
                type: object
                properties:
                  instance_id: {type: integer}
                  affordance: {type: string}
                  affordance_instances: {type: integer}
        "400": {$ref: "#/components/responses/Error"}
        "401": {$ref: "#/components/responses/Error"}
        "403": {$ref: "#/components/responses/Error"}
        "413": {$ref: "#/components/responses/Error"}
        "500": {$ref: "#/components/responses/Error"}
        "503": {$ref: "#/components/responses/Error"}
  /v1/grasps:
    get:
      operationId: listGrasps
      tags: [grasps]
      summary: Every grasp template as taught (role reader)
      responses:
        "200":
          description: templates
          content:
            application/json:
              schema:
                type: object
                properties:
                  grasps:
                    type: array
                    items:
                      type: object
                      properties:
                        id: {type: integer}
                        affordance: {type: string}
                        points: {type: integer}
                        frame: {type: string}
                        pose: {$ref: "#/components/schemas/Pose"}
                        table_normal: {$ref: "#/components/schemas/Vec3"}
                        taught_by: {type: string}
                        taught_at: {type: string}
        "400": {$ref: "#/components/responses/Error"}
        "401": {$ref: "#/components/responses/Error"}
        "403": {$ref: "#/components/responses/Error"}
        "500": {$ref: "#/components/responses/Error"}
        "503": {$ref: "#/components/responses/Error"}
    post:
      operationId: teachGrasp
      tags: [grasps]
      summary: teach-grasp (role teacher)
      requestBody:
        required: true
        content:
          application/json:
            schema:
              type: object
              additionalProperties: false
              required: [cloud, affordance, pose]
              properties:
                cloud: {$ref: "#/components/schemas/Cloud"}
                affordance: {$ref: "#/components/schemas/NameString"}
                pose: {$ref: "#/components/schemas/Pose"}
                table_normal: {$ref: "#/components/schemas/Vec3"}
      responses:
        "201":
          description: template stored
          content:
            application/json:
              schema:
                type: object
                properties:
                  template_id: {type: integer}
                  affordance: {type: string}
                  key_point: {$ref: "#/components/schemas/Vec3"}
                  radius: {type: number}
        "400": {$ref: "#/components/responses/Error"}
        "401": {$ref: "#/components/responses/Error"}
        "403": {$ref: "#/components/responses/Error"}
        "413": {$ref: "#/components/responses/Error"}
        "500": {$ref: "#/components/responses/Error"}
        "503": {$ref: "#/components/responses/Error"}
  /v1/grasps/plan:
    post:
      operationId: planGrasp
      tags: [grasps]
      summary: grasp (role robot)
      requestBody:
        required: true
        content:
          application/json:
            schema:
              type: object
              additionalProperties: false
              required: [cloud]
              properties:
                cloud: {$ref: "#/components/schemas/Cloud"}
                table_normal: {$ref: "#/components/schemas/Vec3"}
                affordance: {$ref: "#/components/schemas/NameString"}
                workspace: {$ref: "#/components/schemas/Workspace"}
      responses:
        "200":
          description: a grasp, or found=false with a reason
          content:
            application/json:
              schema: {$ref: "#/components/schemas/PlanResponse"}
        "400": {$ref: "#/components/responses/Error"}
        "401": {$ref: "#/components/responses/Error"}
        "403": {$ref: "#/components/responses/Error"}
        "413": {$ref: "#/components/responses/Error"}
        "500": {$ref: "#/components/responses/Error"}
        "503": {$ref: "#/components/responses/Error"}
  /v1/export:
    get:
      operationId: export
      tags: [knowledge]
      summary: The whole knowledge base as one bundle (role teacher)
      responses:
        "200":
          description: bundle
          content:
            application/json:
              schema: {$ref: "#/components/schemas/Bundle"}
        "400": {$ref: "#/components/responses/Error"}
        "401": {$ref: "#/components/responses/Error"}
        "403": {$ref: "#/components/responses/Error"}
        "500": {$ref: "#/components/responses/Error"}
        "503": {$ref: "#/components/responses/Error"}
  /v1/import:
    post:
      operationId: import
      tags: [knowledge]
      summary: Add a bundle, all or nothing (role teacher)
      requestBody:
        required: true
        content:
          application/json:
            schema: {$ref: "#/components/schemas/Bundle"}
      responses:
        "200":
          description: what was added
          content:
            application/json:
              schema:
                type: object
                properties:
                  views: {type: integer}
                  new_categories: {type: integer}
                  affordance_instances: {type: integer}
                  grasp_templates: {type: integer}
        "400": {$ref: "#/components/responses/Error"}
        "401": {$ref: "#/components/responses/Error"}
        "403": {$ref: "#/components/responses/Error"}
        "413": {$ref: "#/components/responses/Error"}
        "500": {$ref: "#/components/responses/Error"}
        "503": {$ref: "#/components/responses/Error"}
  /v1/tokens:
    get:
      operationId: listTokens
      tags: [tokens]
      summary: Token names and roles, never secrets (role admin)
      responses:
        "200":
          description: tokens
          content:
            application/json:
              schema:
                type: object
                properties:
                  tokens:
                    type: array
                    items:
                      type: object
                      properties:
                        name: {type: string}
                        role: {$ref: "#/components/schemas/Role"}
                        created_at: {type: string}
                        created_by: {type: string}
                        robots:
                          type: array
                          description: the robots the token may act as (absent for any)
                          items: {$ref: "#/components/schemas/NameString"}
        "400": {$ref: "#/components/responses/Error"}
        "401": {$ref: "#/components/responses/Error"}
        "403": {$ref: "#/components/responses/Error"}
        "500": {$ref: "#/components/responses/Error"}
        "503": {$ref: "#/components/responses/Error"}
    post:
      operationId: createToken
      tags: [tokens]
      summary: Create a token; its secret is shown only in this answer (role admin)
      description: >
        A name that is already a token's is not refused: that token is
        replaced (new role, robots and secret; its old secret no longer
        authenticates) and the answer is 201 as for a new one.
      requestBody:
        required: true
        content:
          application/json:
            schema:
              type: object
              additionalProperties: false
              required: [name, role]
              properties:
                name: {$ref: "#/components/schemas/NameString"}
                role: {$ref: "#/components/schemas/Role"}
                robots:
                  type: array
                  description: the robots the token may act as (posting scenes, acting by TrackID); absent or empty for any
                  maxItems: 1000
                  items: {$ref: "#/components/schemas/NameString"}
      responses:
        "201":
          description: created
          content:
            application/json:
              schema:
                type: object
                properties:
                  name: {type: string}
                  role: {$ref: "#/components/schemas/Role"}
                  token: {type: string}
                  robots:
                    type: array
                    items: {type: string}
        "400": {$ref: "#/components/responses/Error"}
        "401": {$ref: "#/components/responses/Error"}
        "403": {$ref: "#/components/responses/Error"}
        "413": {$ref: "#/components/responses/Error"}
        "500": {$ref: "#/components/responses/Error"}
        "503": {$ref: "#/components/responses/Error"}
  /v1/tokens/{name}:
    parameters:
      - $ref: "#/components/parameters/Name"
    delete:
      operationId: deleteToken
      tags: [tokens]
      summary: Revoke a token (role admin)
      responses:
        "200":
          description: deleted
          content:
            application/json:
              schema:
                type: object
                required: [deleted]
                properties:
                  deleted: {type: string, description: the token's name}
        "400": {$ref: "#/components/responses/Error"}
        "401": {$ref: "#/components/responses/Error"}
        "403": {$ref: "#/components/responses/Error"}
        "404": {$ref: "#/components/responses/Error"}
        "500": {$ref: "#/components/responses/Error"}
        "503": {$ref: "#/components/responses/Error"}
  /v1/whoami:
    get:
      operationId: whoAmI
      tags: [service]
      summary: The token's name, role and what it may do (the web console)
      responses:
        "200":
          description: the caller
          content:
            application/json:
              schema:
                type: object
                properties:
                  name: {type: string}
                  role: {$ref: "#/components/schemas/Role"}
                  may:
                    type: object
                    properties:
                      ask: {type: boolean}
                      plan: {type: boolean}
                      teach: {type: boolean}
                      transfer: {type: boolean}
                      admin: {type: boolean}
        "400": {$ref: "#/components/responses/Error"}
        "401": {$ref: "#/components/responses/Error"}
        "403": {$ref: "#/components/responses/Error"}
        "500": {$ref: "#/components/responses/Error"}
        "503": {$ref: "#/components/responses/Error"}
  /v1/audit:
    get:
      operationId: audit
      tags: [service]
      summary: The audit log, newest first, paged backwards (role teacher)
      parameters:
        - {name: limit, in: query, schema: {type: integer, minimum: 1, maximum: 1000, default: 50}}
        - {name: before, in: query, description: only rows with a smaller id, schema: {type: integer, minimum: 1}}
      responses:
        "200":
          description: one page
          content:
            application/json:
              schema:
                type: object
                properties:
                  entries:
                    type: array
                    items:
                      type: object
                      properties:
                        id: {type: integer}
                        at: {type: string}
                        actor: {type: string}
                        action: {type: string}
                        subject: {type: string}
                        detail: {type: object}
                  next_before: {type: integer, nullable: true}
        "400": {$ref: "#/components/responses/Error"}
        "401": {$ref: "#/components/responses/Error"}
        "403": {$ref: "#/components/responses/Error"}
        "500": {$ref: "#/components/responses/Error"}
        "501": {$ref: "#/components/responses/Error"}
        "503": {$ref: "#/components/responses/Error"}
  /:
    get:
      operationId: consoleIndex
      tags: [console]
      summary: The web console's index.html (docs/web.md)
      security: []
      responses:
        "200":
          description: the console
          content:
            text/html: {schema: {type: string}}
        "400": {$ref: "#/components/responses/Error"}
        "404":
          description: the console is not built; a plain page says how to build it
          content:
            text/plain: {schema: {type: string}}
        "500": {$ref: "#/components/responses/Error"}
        "503": {$ref: "#/components/responses/Error"}
  /assets/{file}:
    get:
      operationId: consoleAsset
      tags: [console]
      summary: The web console's built assets (js, css, images)
      security: []
      parameters:
        - {name: file, in: path, required: true, schema: {type: string, pattern: "^[A-Za-z0-9_.-]{1,128}$"}}
      responses:
        "200":
          description: the file, with its content type
        "400": {$ref: "#/components/responses/Error"}
        "404": {$ref: "#/components/responses/Error"}
        "500": {$ref: "#/components/responses/Error"}
        "503": {$ref: "#/components/responses/Error"}
  /v1/robots/{robot}/scenes:
    post:
      operationId: postScene
      tags: [scenes]
      summary: Post what the robot's camera sees; the objects on the table with TrackIDs (role robot)
      description: >
        Detects the table and the objects on it, associates them with the
        robot's tracks (its working memory) and answers each with its box,
        category and affordance (recognised once per track, again when the
        view changed enough or the knowledge changed). docs/scenes.md.
      parameters:
        - {name: robot, in: path, required: true, schema: {$ref: "#/components/schemas/NameString"}}
      requestBody:
        required: true
        content:
          application/json:
            schema: {$ref: "#/components/schemas/SceneRequest"}
      responses:
        "200":
          description: >
            the objects of this frame; when no table is found in the scene
            the answer is 200 too, with "table": null and "objects": [] (the
            robot's tracks count a missed frame)
          content:
            application/json:
              schema: {$ref: "#/components/schemas/SceneResponse"}
        "400": {$ref: "#/components/responses/Error"}
        "401": {$ref: "#/components/responses/Error"}
        "403": {$ref: "#/components/responses/Error"}
        "413": {$ref: "#/components/responses/Error"}
        "500": {$ref: "#/components/responses/Error"}
        "503": {$ref: "#/components/responses/Error"}
  /v1/robots:
    get:
      operationId: listRobots
      tags: [scenes]
      summary: The robots that have posted scenes (role reader)
      responses:
        "200":
          description: one entry per robot
          content:
            application/json:
              schema:
                type: object
                properties:
                  robots:
                    type: array
                    items:
                      type: object
                      properties:
                        robot: {type: string}
                        frames: {type: integer}
                        objects: {type: integer}
                        updated: {type: string, format: date-time}
        "400": {$ref: "#/components/responses/Error"}
        "401": {$ref: "#/components/responses/Error"}
        "403": {$ref: "#/components/responses/Error"}
        "500": {$ref: "#/components/responses/Error"}
        "503": {$ref: "#/components/responses/Error"}
  /v1/robots/{robot}:
    get:
      operationId: getRobot
      tags: [scenes]
      summary: One robot's summary, as in the list (role reader)
      parameters:
        - {name: robot, in: path, required: true, schema: {type: string}}
      responses:
        "200":
          description: the robot's frames, active tracks and latest scene time
          content:
            application/json:
              schema:
                type: object
                properties:
                  robot: {type: string}
                  frames: {type: integer}
                  objects: {type: integer}
                  updated: {type: string, format: date-time}
        "400": {$ref: "#/components/responses/Error"}
        "401": {$ref: "#/components/responses/Error"}
        "403": {$ref: "#/components/responses/Error"}
        "404": {$ref: "#/components/responses/Error"}
        "500": {$ref: "#/components/responses/Error"}
        "503": {$ref: "#/components/responses/Error"}
  /v1/robots/{robot}/objects:
    get:
      operationId: listObjects
      tags: [scenes]
      summary: The robot's world model, every active track (role reader)
      parameters:
        - {name: robot, in: path, required: true, schema: {$ref: "#/components/schemas/NameString"}}
      responses:
        "200":
          description: the tracked objects
          content:
            application/json:
              schema:
                type: object
                properties:
                  robot: {type: string}
                  epoch: {$ref: "#/components/schemas/Epoch"}
                  frame: {type: integer, description: "the number of the robot's latest scene (SceneResponse.frame)"}
                  objects:
                    type: array
                    items: {$ref: "#/components/schemas/SceneObject"}
        "400": {$ref: "#/components/responses/Error"}
        "401": {$ref: "#/components/responses/Error"}
        "403": {$ref: "#/components/responses/Error"}
        "404": {$ref: "#/components/responses/Error"}
        "500": {$ref: "#/components/responses/Error"}
        "503": {$ref: "#/components/responses/Error"}
  /v1/robots/{robot}/objects/{track_id}:
    get:
      operationId: getObject
      tags: [scenes]
      summary: One tracked object, with the epoch (role reader)
      parameters:
        - {name: robot, in: path, required: true, schema: {$ref: "#/components/schemas/NameString"}}
        - {name: track_id, in: path, required: true, schema: {type: integer, minimum: 1}}
        - {name: epoch, in: query, required: false, description: "the epoch the TrackID came with: 409 when it is not the current one", schema: {$ref: "#/components/schemas/Epoch"}}
      responses:
        "200":
          description: the object
          content:
            application/json:
              schema: {$ref: "#/components/schemas/SceneObject"}
        "400": {$ref: "#/components/responses/Error"}
        "401": {$ref: "#/components/responses/Error"}
        "403": {$ref: "#/components/responses/Error"}
        "404": {$ref: "#/components/responses/Error"}
        "409": {$ref: "#/components/responses/StaleEpoch"}
        "500": {$ref: "#/components/responses/Error"}
        "503": {$ref: "#/components/responses/Error"}
  /v1/robots/{robot}/scene:
    get:
      operationId: latestScene
      tags: [scenes]
      summary: The latest scene for display, thinned to at most 60,000 points (role reader)
      parameters:
        - {name: robot, in: path, required: true, schema: {$ref: "#/components/schemas/NameString"}}
        - {name: after, in: query, required: false, description: "answer 204 when this is still the latest frame", schema: {type: integer, minimum: 0}}
      responses:
        "200":
          description: the scene
          content:
            application/json:
              schema:
                type: object
                properties:
                  frame: {type: integer}
                  encoding: {type: string, enum: [xyzrgb32]}
                  count: {type: integer}
                  data: {type: string, format: byte}
        "204":
          description: no newer frame than `after`
        "400": {$ref: "#/components/responses/Error"}
        "401": {$ref: "#/components/responses/Error"}
        "403": {$ref: "#/components/responses/Error"}
        "404": {$ref: "#/components/responses/Error"}
        "500": {$ref: "#/components/responses/Error"}
        "503": {$ref: "#/components/responses/Error"}
  /v1/robots/{robot}/objects/{track_id}/category:
    post:
      operationId: trackCategory
      tags: [scenes]
      summary: teach-category or correct-category by TrackID (role teacher)
      parameters:
        - {name: robot, in: path, required: true, schema: {$ref: "#/components/schemas/NameString"}}
        - {name: track_id, in: path, required: true, schema: {type: integer, minimum: 1}}
        - {name: epoch, in: query, required: false, description: "as the body's epoch", schema: {$ref: "#/components/schemas/Epoch"}}
      requestBody:
        required: true
        content:
          application/json:
            schema:
              type: object
              additionalProperties: false
              required: [category]
              properties:
                epoch: {$ref: "#/components/schemas/Epoch"}
                category: {$ref: "#/components/schemas/NameString"}
                correction: {type: boolean, default: false}
      responses:
        "201":
          description: done with the track's latest view
          content:
            application/json:
              schema: {$ref: "#/components/schemas/TeachViewResponse"}
        "400": {$ref: "#/components/responses/Error"}
        "401": {$ref: "#/components/responses/Error"}
        "403": {$ref: "#/components/responses/Error"}
        "404": {$ref: "#/components/responses/Error"}
        "409": {$ref: "#/components/responses/StaleEpoch"}
        "413": {$ref: "#/components/responses/Error"}
        "500": {$ref: "#/components/responses/Error"}
        "503": {$ref: "#/components/responses/Error"}
  /v1/robots/{robot}/objects/{track_id}/recognize:
    post:
      operationId: trackRecognize
      tags: [scenes]
      summary: ask-category by TrackID (role reader)
      parameters:
        - {name: robot, in: path, required: true, schema: {$ref: "#/components/schemas/NameString"}}
        - {name: track_id, in: path, required: true, schema: {type: integer, minimum: 1}}
        - {name: epoch, in: query, required: false, description: "as the body's epoch", schema: {$ref: "#/components/schemas/Epoch"}}
      requestBody:
        required: true
        content:
          application/json:
            schema:
              type: object
              additionalProperties: false
              properties:
                epoch: {$ref: "#/components/schemas/Epoch"}
                top: {type: integer, minimum: 1, maximum: 100, default: 5}
      responses:
        "200":
          description: done with the track's latest view
          content:
            application/json:
              schema: {$ref: "#/components/schemas/RecognizeResponse"}
        "400": {$ref: "#/components/responses/Error"}
        "401": {$ref: "#/components/responses/Error"}
        "403": {$ref: "#/components/responses/Error"}
        "404": {$ref: "#/components/responses/Error"}
        "409": {$ref: "#/components/responses/StaleEpoch"}
        "413": {$ref: "#/components/responses/Error"}
        "500": {$ref: "#/components/responses/Error"}
        "503": {$ref: "#/components/responses/Error"}
  /v1/robots/{robot}/objects/{track_id}/affordance:
    post:
      operationId: trackAffordance
      tags: [scenes]
      summary: teach-affordance by TrackID (role teacher)
      parameters:
        - {name: robot, in: path, required: true, schema: {$ref: "#/components/schemas/NameString"}}
        - {name: track_id, in: path, required: true, schema: {type: integer, minimum: 1}}
        - {name: epoch, in: query, required: false, description: "as the body's epoch", schema: {$ref: "#/components/schemas/Epoch"}}
      requestBody:
        required: true
        content:
          application/json:
            schema:
              type: object
              additionalProperties: false
              required: [affordance]
              properties:
                epoch: {$ref: "#/components/schemas/Epoch"}
                affordance: {$ref: "#/components/schemas/NameString"}
      responses:
        "201":
          description: done with the track's latest view
          content:
            application/json:
              schema: {type: object}
        "400": {$ref: "#/components/responses/Error"}
        "401": {$ref: "#/components/responses/Error"}
        "403": {$ref: "#/components/responses/Error"}
        "404": {$ref: "#/components/responses/Error"}
        "409": {$ref: "#/components/responses/StaleEpoch"}
        "413": {$ref: "#/components/responses/Error"}
        "500": {$ref: "#/components/responses/Error"}
        "503": {$ref: "#/components/responses/Error"}
  /v1/robots/{robot}/objects/{track_id}/grasps:
    post:
      operationId: trackGrasp
      tags: [scenes]
      summary: teach-grasp by TrackID, X_WG in the scene cloud's frame (role teacher)
      parameters:
        - {name: robot, in: path, required: true, schema: {$ref: "#/components/schemas/NameString"}}
        - {name: track_id, in: path, required: true, schema: {type: integer, minimum: 1}}
        - {name: epoch, in: query, required: false, description: "as the body's epoch", schema: {$ref: "#/components/schemas/Epoch"}}
      requestBody:
        required: true
        content:
          application/json:
            schema:
              type: object
              additionalProperties: false
              required: [pose, affordance]
              properties:
                epoch: {$ref: "#/components/schemas/Epoch"}
                pose: {$ref: "#/components/schemas/Pose"}
                affordance: {$ref: "#/components/schemas/NameString"}
      responses:
        "201":
          description: done with the track's latest view
          content:
            application/json:
              schema: {type: object}
        "400": {$ref: "#/components/responses/Error"}
        "401": {$ref: "#/components/responses/Error"}
        "403": {$ref: "#/components/responses/Error"}
        "404": {$ref: "#/components/responses/Error"}
        "409": {$ref: "#/components/responses/StaleEpoch"}
        "413": {$ref: "#/components/responses/Error"}
        "500": {$ref: "#/components/responses/Error"}
        "503": {$ref: "#/components/responses/Error"}
  /v1/robots/{robot}/objects/{track_id}/grasps/plan:
    post:
      operationId: trackPlanGrasp
      tags: [scenes]
      summary: grasp (plan) by TrackID (role robot)
      parameters:
        - {name: robot, in: path, required: true, schema: {$ref: "#/components/schemas/NameString"}}
        - {name: track_id, in: path, required: true, schema: {type: integer, minimum: 1}}
        - {name: epoch, in: query, required: false, description: "as the body's epoch", schema: {$ref: "#/components/schemas/Epoch"}}
      requestBody:
        required: true
        content:
          application/json:
            schema:
              type: object
              additionalProperties: false
              properties:
                epoch: {$ref: "#/components/schemas/Epoch"}
                affordance: {$ref: "#/components/schemas/NameString"}
                workspace: {$ref: "#/components/schemas/Workspace"}
      responses:
        "200":
          description: done with the track's latest view
          content:
            application/json:
              schema: {$ref: "#/components/schemas/PlanResponse"}
        "400": {$ref: "#/components/responses/Error"}
        "401": {$ref: "#/components/responses/Error"}
        "403": {$ref: "#/components/responses/Error"}
        "404": {$ref: "#/components/responses/Error"}
        "409": {$ref: "#/components/responses/StaleEpoch"}
        "413": {$ref: "#/components/responses/Error"}
        "500": {$ref: "#/components/responses/Error"}
        "503": {$ref: "#/components/responses/Error"}
components:
  securitySchemes:
    bearer:
      type: http
      scheme: bearer
  parameters:
    Name:
      name: name
      in: path
      required: true
      schema: {$ref: "#/components/schemas/NameString"}
  responses:
    StaleEpoch:
      description: >
        ABORTED: the request's epoch is not the robot's current one (its
        working memory is new: engramd restarted, another replica answers,
        or the robot was forgotten); the message names both epochs and
        nothing was done. Post a scene for new TrackIDs.
      content:
        application/json:
          schema: {$ref: "#/components/schemas/Error"}
    Error:
      description: >
        The error body; the message starts with the JSON pointer of the bad
        field. Status from the code: INVALID_ARGUMENT, FAILED_PRECONDITION,
        OUT_OF_RANGE 400; UNAUTHENTICATED 401; PERMISSION_DENIED 403;
        NOT_FOUND 404; ALREADY_EXISTS, ABORTED 409; RESOURCE_EXHAUSTED 413;
        CANCELLED 499; UNIMPLEMENTED 501; UNAVAILABLE 503 (with Retry-After);
        DEADLINE_EXCEEDED 504; INTERNAL, DATA_LOSS, UNKNOWN 500 (message
        "internal error").
      content:
        application/json:
          schema: {$ref: "#/components/schemas/Error"}
  schemas:
    Error:
      type: object
      required: [error]
      properties:
        error:
          type: object
          required: [code, message]
          properties:
            code:
              type: string
              enum: [CANCELLED, UNKNOWN, INVALID_ARGUMENT, DEADLINE_EXCEEDED,
                     NOT_FOUND, ALREADY_EXISTS, PERMISSION_DENIED,
                     RESOURCE_EXHAUSTED, FAILED_PRECONDITION, ABORTED,
                     OUT_OF_RANGE, UNIMPLEMENTED, INTERNAL, UNAVAILABLE,
                     DATA_LOSS, UNAUTHENTICATED]
            message: {type: string}
    Readiness:
      type: object
      required: [status, applied_change, seen_change, database]
      properties:
        status: {type: string, enum: [ready, catching_up]}
        applied_change: {type: integer, description: the last change-log id this replica applied}
        seen_change: {type: integer, description: the newest change-log id it has seen}
        database: {type: string, enum: [reachable, unreachable]}
    NameString:
      type: string
      pattern: "^[A-Za-z0-9][A-Za-z0-9_.-]{0,63}$"
    Role:
      type: string
      enum: [admin, teacher, robot, reader]
    Vec3:
      type: array
      items: {type: number}
      minItems: 3
      maxItems: 3
    Pose:
      type: object
      additionalProperties: false
      required: [position, orientation]
      properties:
        position: {$ref: "#/components/schemas/Vec3"}
        orientation:
          description: unit quaternion [qx, qy, qz, qw] (ROS order)
          type: array
          items: {type: number}
          minItems: 4
          maxItems: 4
    Cloud:
      description: >
        A point cloud in metres, in the frame it names (poses in answers come
        back in it). Either "points" (rows of x, y, z or x, y, z, r, g, b) or
        an encoding with base64 "data": xyz32 (LE float32 x y z), xyzrgb32
        (plus r g b as float32 0..255), pcd (a PCD file).
      type: object
      additionalProperties: false
      properties:
        frame: {type: string, minLength: 1, maxLength: 256, default: world}
        encoding: {type: string, enum: [points, xyz32, xyzrgb32, pcd], default: points}
        points:
          type: array
          minItems: 3
          items:
            type: array
            items: {type: number}
            minItems: 3
            maxItems: 6
        data: {type: string, format: byte}
    SceneCloud:
      description: >
        A Cloud plus, for an organized cloud from an RGB-D camera, width
        and height (width * height points, row-major). The binary
        encodings and PCD keep NaN points in an organized cloud, so that
        point indices are pixel indices; a PCD's own layout is used when
        width and height are not given. Only a scene's cloud takes width
        and height: elsewhere a Cloud with them is refused (400).
      type: object
      additionalProperties: false
      properties:
        frame: {type: string, minLength: 1, maxLength: 256, default: world}
        encoding: {type: string, enum: [points, xyz32, xyzrgb32, pcd], default: points}
        points:
          type: array
          minItems: 3
          items:
            type: array
            items: {type: number}
            minItems: 3
            maxItems: 6
        data: {type: string, format: byte}
        width: {type: integer, minimum: 1, maximum: 100000}
        height: {type: integer, minimum: 1, maximum: 100000}
    TeachViewRequest:
      type: object
      additionalProperties: false
      required: [cloud]
      properties:
        cloud: {$ref: "#/components/schemas/Cloud"}
        correction: {type: boolean, default: false}
    TeachViewResponse:
      type: object
      properties:
        view_id: {type: integer}
        category: {type: string}
        correction: {type: boolean}
        created_category: {type: boolean}
        category_views: {type: integer}
    RecognizeRequest:
      type: object
      additionalProperties: false
      required: [cloud]
      properties:
        cloud: {$ref: "#/components/schemas/Cloud"}
        table_normal: {$ref: "#/components/schemas/Vec3"}
        top: {type: integer, minimum: 1, maximum: 100, default: 5}
    Affordance:
      type: object
      properties:
        name: {type: string, description: "the affordance, or Unknown"}
        known: {type: boolean}
        distance: {type: number}
        nearest_instance: {type: integer}
    RecognizeResponse:
      type: object
      properties:
        category:
          type: string
          nullable: true
          description: The category, or "Unknown" when the object is none of the taught ones; null before anything is taught.
        known: {type: boolean, description: "False for Unknown and before anything is taught."}
        nearest: {type: string, nullable: true, description: "The best category, also when Unknown."}
        confidence: {type: number, nullable: true, minimum: 0, maximum: 1, description: "The probability that the answer is right (calibrated; not the posterior)."}
        novelty: {type: number, nullable: true, description: "The open-set rule's score: nearest-view distance relative to the category's own views."}
        reason: {type: string}
        scores:
          type: array
          items:
            type: object
            properties:
              category: {type: string}
              posterior: {type: number}
              log_likelihood: {type: number}
        affordance:
          description: >
            An object here (name, known, distance, nearest_instance); a
            scene's tracked object (SceneObject) answers its affordance as a
            bare name string instead.
          allOf: [{$ref: "#/components/schemas/Affordance"}]
        object:
          type: object
          properties:
            box_center: {$ref: "#/components/schemas/Vec3"}
            box_dimensions: {$ref: "#/components/schemas/Vec3"}
            points: {type: integer}
        frame: {type: string, description: "the coordinate frame of the request's cloud (Cloud.frame), the frame of object.box_center"}
    CategoryList:
      type: object
      properties:
        categories:
          type: array
          items:
            type: object
            properties:
              name: {type: string}
              views: {type: integer}
              corrections: {type: integer}
        total_views: {type: integer}
    CategoryDetail:
      type: object
      properties:
        name: {type: string}
        views: {type: integer}
        corrections: {type: integer}
        view_list:
          type: array
          items:
            type: object
            properties:
              id: {type: integer}
              points: {type: integer}
              points_used: {type: integer}
              frame: {type: string}
              correction: {type: boolean}
              taught_by: {type: string}
              taught_at: {type: string}
    Workspace:
      type: object
      additionalProperties: false
      properties:
        base: {$ref: "#/components/schemas/Vec3"}
        max_reach: {type: number, exclusiveMinimum: true, minimum: 0}
        box:
          type: object
          additionalProperties: false
          required: [min, max]
          properties:
            min: {$ref: "#/components/schemas/Vec3"}
            max: {$ref: "#/components/schemas/Vec3"}
    Candidate:
      type: object
      properties:
        pose: {$ref: "#/components/schemas/Pose"}
        key_point: {$ref: "#/components/schemas/Vec3"}
        template_id: {type: integer}
        score: {type: number, description: "Mahalanobis distance, lower is better"}
    PlanResponse:
      type: object
      properties:
        found: {type: boolean}
        reason: {type: string}
        affordance: {$ref: "#/components/schemas/Affordance"}
        grasp:
          allOf: [{$ref: "#/components/schemas/Candidate"}]
          nullable: true
        alternatives:
          type: array
          items: {$ref: "#/components/schemas/Candidate"}
        frame: {type: string, description: "the coordinate frame of the request's cloud (Cloud.frame), the frame of the poses"}
    Bundle:
      type: object
      additionalProperties: false
      required: [format, version]
      properties:
        format: {type: string, enum: [engram-knowledge]}
        version: {type: integer, enum: [1]}
        exported_at: {type: string}
        good:
          type: object
          properties:
            bins: {type: integer}
            sign_rule: {type: string}
        views:
          type: array
          items:
            type: object
            additionalProperties: false
            required: [category, cloud]
            properties:
              category: {$ref: "#/components/schemas/NameString"}
              correction: {type: boolean}
              taught_by: {type: string}
              taught_at: {type: string}
              cloud: {$ref: "#/components/schemas/Cloud"}
        affordance_instances:
          type: array
          items:
            type: object
            additionalProperties: false
            required: [affordance, cloud]
            properties:
              affordance: {$ref: "#/components/schemas/NameString"}
              table_normal: {$ref: "#/components/schemas/Vec3"}
              taught_by: {type: string}
              taught_at: {type: string}
              cloud: {$ref: "#/components/schemas/Cloud"}
        grasp_templates:
          type: array
          items:
            type: object
            additionalProperties: false
            required: [affordance, pose, cloud]
            properties:
              affordance: {$ref: "#/components/schemas/NameString"}
              table_normal: {$ref: "#/components/schemas/Vec3"}
              pose: {$ref: "#/components/schemas/Pose"}
              taught_by: {type: string}
              taught_at: {type: string}
              cloud: {$ref: "#/components/schemas/Cloud"}
    Info:
      type: object
      properties:
        name: {type: string}
        version: {type: string}
        schema_version: {type: integer}
        database: {type: string}
        auth: {type: string, enum: [bearer, none]}
        robots_may_teach: {type: boolean}
        principal:
          type: object
          properties:
            name: {type: string}
            role: {$ref: "#/components/schemas/Role"}
        parameters: {type: object}
        limits:
          type: object
          properties:
            max_body_bytes: {type: integer}
            max_points: {type: integer}
            min_points: {type: integer}
        counts:
          type: object
          properties:
            categories: {type: integer}
            views: {type: integer}
            corrections: {type: integer}
            affordance_instances: {type: integer}
            grasp_templates: {type: integer}
    SceneRequest:
      type: object
      additionalProperties: false
      required: [cloud]
      properties:
        cloud: {$ref: "#/components/schemas/SceneCloud"}
        sensor_pose:
          description: X_WS, the sensor in a gravity-aligned world, for a cloud in the sensor's frame (gives the up direction).
          allOf: [{$ref: "#/components/schemas/Pose"}]
        table_normal:
          description: The table's up direction in the cloud's frame.
          allOf: [{$ref: "#/components/schemas/Vec3"}]
        viewpoint:
          description: Where the sensor was, in the cloud's frame, for a cloud that is not in the sensor's frame (a robot's base frame; give table_normal too). Default the origin.
          allOf: [{$ref: "#/components/schemas/Vec3"}]
        include_indices: {type: boolean, default: false}
    SceneObject:
      type: object
      properties:
        track_id: {type: integer}
        box:
          type: object
          properties:
            center: {$ref: "#/components/schemas/Vec3"}
            dimensions: {$ref: "#/components/schemas/Vec3"}
            orientation: {type: array, items: {type: number}, minItems: 4, maxItems: 4, description: "R_SB, x y z w"}
        points: {type: integer}
        category: {type: string, nullable: true}
        known: {type: boolean, nullable: true}
        nearest: {type: string, nullable: true}
        confidence: {type: number, nullable: true, minimum: 0, maximum: 1, description: "The probability that the category answer is right."}
        posterior: {type: number, nullable: true, description: "The naive Bayes posterior of nearest (not calibrated)."}
        scores:
          type: array
          items:
            type: object
            properties:
              category: {type: string}
              posterior: {type: number}
        affordance:
          type: string
          nullable: true
          description: >
            The affordance's bare name ("Unknown" when no taught instance is
            near), null until the track is first recognised; not the
            Affordance object of RecognizeResponse and PlanResponse.
        first_frame: {type: integer}
        last_frame: {type: integer}
        missed: {type: integer}
        indices: {type: array, items: {type: integer}, description: "only with include_indices"}
        epoch:
          description: only in the answer for one object (GET .../objects/{track_id})
          allOf: [{$ref: "#/components/schemas/Epoch"}]
    Epoch:
      type: string
      pattern: "^[A-Za-z0-9.-]{1,64}$"
      description: >
        The robot's working memory on the engramd that answered: 24 hex
        digits of the process (start time, 64 random bits), a dot, the
        count of robot memories it has made. A by-TrackID request may send
        it back (body field or ?epoch=) to be refused with 409 once that
        memory is gone (docs/fleet.md).
      example: "6763a1f29f3c0d1e2a4b5c6d.1"
    SceneResponse:
      type: object
      properties:
        robot: {type: string}
        epoch: {$ref: "#/components/schemas/Epoch"}
        frame:
          type: integer
          description: >
            The number of this scene among the robot's (1, 2, ...), not a
            coordinate frame: the cloud's coordinate frame is the request's
            cloud.frame, and answers of /v1/recognize and /v1/grasps/plan
            use "frame" for that string.
        table:
          type: object
          nullable: true
          properties:
            normal: {$ref: "#/components/schemas/Vec3"}
            point: {$ref: "#/components/schemas/Vec3"}
        objects:
          type: array
          items: {$ref: "#/components/schemas/SceneObject"}
        timing_ms:
          type: object
          description: server-side milliseconds per stage (thread CPU time)
          properties:
            decode: {type: number}
            filter: {type: number}
            plane: {type: number}
            clusters: {type: number}
            descriptors: {type: number}
            recognition: {type: number}
            total: {type: number, description: wall time}
