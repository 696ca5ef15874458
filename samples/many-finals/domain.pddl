;; Tea -- the robot's own model.
;;
;; Asked to serve a cup of tea, the robot has real choices, and every choice
;; leaves its mark on the final state:
;;   * heat the water in the kettle or in the microwave (whichever works);
;;   * brew into the blue cup or into the red mug (whichever is clean);
;;   * add sugar or not (if the sugar bowl is out), before or after serving.
;; Water is heated only once: after the tea is brewed the robot will not heat
;; water again, so every plan ends in one of a handful of states.

(define (domain tea)
  (:requirements :strips :typing :negative-preconditions)

  (:types
    cup heater - object
    kettle microwave - heater)

  (:predicates
    (works ?h - heater)         ; static: the appliance is there and working
    (sugar-out)                 ; static: the sugar bowl is on the counter
    (hot-water)                 ; there is hot water ready to brew with
    (used ?h - heater)
    (clean ?c - cup)
    (tea-in ?c - cup)
    (brewed)                    ; the tea has been made (no second round)
    (sweet ?c - cup)
    (served))

  (:action heat-water
    :parameters (?h - heater)
    :precondition (and (works ?h) (not (hot-water)) (not (brewed)))
    :effect (and (hot-water) (used ?h)))

  (:action brew
    :parameters (?c - cup)
    :precondition (and (hot-water) (clean ?c))
    :effect (and (not (hot-water)) (not (clean ?c)) (tea-in ?c) (brewed)))

  (:action sweeten
    :parameters (?c - cup)
    :precondition (and (tea-in ?c) (sugar-out))
    :effect (sweet ?c))

  (:action serve
    :parameters (?c - cup)
    :precondition (tea-in ?c)
    :effect (served))
)
