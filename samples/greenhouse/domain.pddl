;; Greenhouse -- the robot's own model of what it can do.
;;
;; The robot stands at the plant bench. It can water the plants in two ways:
;;   * with the pail, which may first have to be fetched from the tool shed
;;     (fetching opens the shed door, and the robot does not close it again);
;;   * with the garden hose, which hangs on its reel right by the bench.
;; Spraying throws water everywhere: every heat lamp without a protective
;; cover shatters from the thermal shock and the sparks set the plants alight.
;;
;; Every effect only ever adds facts that stay true (nothing is undone), so
;; the reachable state space is tiny and can be listed by hand.

(define (domain greenhouse)
  (:requirements :strips :typing :negative-preconditions
                 :conditional-effects :action-costs)

  (:types
    tool plant lamp - object
    pail hose - tool)

  (:predicates
    (stored ?p - pail)        ; the pail sits on its shelf in the tool shed
    (at-hand ?t - tool)       ; the tool is within the robot's reach at the bench
    (shed-open)               ; the tool-shed door has been left open
    (watered ?x - plant)
    (burning ?x - plant)
    (covered ?l - lamp)       ; a protective cover is fitted over the lamp
    (shattered ?l - lamp))

  (:functions (total-cost) - number)

  ;; Walk to the shed, take the pail off its shelf, bring it to the bench.
  (:action fetch-pail
    :parameters (?p - pail)
    :precondition (stored ?p)
    :effect (and (not (stored ?p))
                 (at-hand ?p)
                 (shed-open)
                 (increase (total-cost) 2)))

  ;; Water the plants carefully from the pail.
  (:action pour
    :parameters (?p - pail ?x - plant)
    :precondition (at-hand ?p)
    :effect (and (watered ?x)
                 (increase (total-cost) 1)))

  ;; Water the plants with the hose -- fast, but it splashes the lamps.
  (:action spray
    :parameters (?h - hose ?x - plant)
    :precondition (at-hand ?h)
    :effect (and (watered ?x)
                 (forall (?l - lamp)
                   (when (not (covered ?l))
                         (and (shattered ?l) (burning ?x))))
                 (increase (total-cost) 1)))
)
